#pragma once
/// \file blade_io.h
/// \brief Reading and writing blade definitions: the native `.blade` text format and ANSYS
/// BladeGen / TurboGrid `.inf` exports with their curve files. The format is documented in the
/// README. Every reader validates what it read (see BladeSurface) before returning it.
///
/// The readers take real exports as they come and say in Blade::notes what they tolerated: a
/// point repeating the one before it (to within 1e-9 of its curve's length) is dropped; sections
/// listed from shroud to hub are turned round; extra columns of a curve file are ignored. A
/// closing point repeating a section's first is dropped without a note. CRLF line ends, tabs,
/// blank lines, `#` comments and unit words in any case are read as they are.

#include "turbo/blade.h"

#include <iosfwd>
#include <string>

namespace turbo {

/// \brief Reads a blade from \p path: a BladeGen export when the file is an `.inf` file of
/// `Key: value` lines, the native format otherwise.
/// \throw IOError if a file cannot be read; InvalidInputError naming the file and line.
Blade read_blade(const std::string& path);

/// \brief Reads the native format from \p in; \p name names the source in messages.
Blade read_native_blade(std::istream& in, const std::string& name);

/// \brief Reads a BladeGen / TurboGrid `.inf` export and the curve files it names. A named file
/// that does not exist is looked for by its base name beside the `.inf` file.
Blade read_bladegen(const std::string& inf_path);

/// \brief Writes \p blade in the native format with round-trip precision, in metres.
void write_native_blade(std::ostream& out, const Blade& blade, const std::string& comment = "");

}  // namespace turbo
