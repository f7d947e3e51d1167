#pragma once
/// \file stack_io.h
/// \brief Stack files. `.om` (OpenMesh binary with persistent properties) holds a stack
/// losslessly: write -> read -> write gives the same bytes. `.off` holds one layer as a plain
/// mesh with 3-D surface coordinates, for viewers.
///
/// In the `.om` file: vertex properties "turbo:role", "turbo:partner" and one (m', theta)
/// property "turbo:q:NNN" per layer; mesh properties "turbo:meta" (a text header: format
/// version, machine, layer count, source layer, O-grid size, which layers are set, provenance
/// and a checksum of everything else), "turbo:spans", "turbo:hub", "turbo:shroud" and one
/// "turbo:ogrid:NNN" per layer. Unset coordinates are NaN.

#include "turbo/stack.h"

#include <iosfwd>
#include <string>

namespace turbo {

/// \brief Writes \p stack as `.om` to \p out. Not concurrently with another write of the same
/// stack (the writer attaches file-only properties to it while it works).
/// \throw IOError on a write error.
void write_stack(std::ostream& out, const LayerStack& stack);

/// \brief Reads a `.om` stack from \p in to its end; \p name names the source in messages.
/// The stream is left at its end with its fail and eof bits clear, whatever its exception mask.
/// \throw InvalidInputError naming \p name for a foreign, truncated or inconsistent file;
/// IOError on a read error.
LayerStack read_stack(std::istream& in, const std::string& name);

/// \brief The stack in \p bytes (a whole `.om` file); as read_stack.
LayerStack read_stack_bytes(const std::string& bytes, const std::string& name);

/// \brief Reads a stack from \p path, or from stdin for "" or "-".
/// \throw IOError if it cannot be read; InvalidInputError as read_stack.
LayerStack read_stack_file(const std::string& path);

/// \brief How messages name input \p path: "<stdin>" for "" or "-" (read from stdin), else \p path.
std::string input_name(const std::string& path);

/// \brief The bytes of the file \p path (stdin for "" or "-"), in one read of its size where it
/// has one.
/// \throw IOError for a directory, a file that cannot be opened, or a read error.
std::string read_file_bytes(const std::string& path);

/// \brief What writing a layer as OFF includes.
struct OffOptions {
    bool ogrid = false;  ///< also the O-grid quads (as 4-sided faces)
};

/// \brief Writes layer \p k as an OFF mesh with 3-D coordinates on its surface.
/// \throw InvalidInputError if the layer's interior nodes are unset or k is out of range.
void write_layer_off(std::ostream& out, const LayerStack& stack, int k, const OffOptions& o = {});

namespace detail {
/// \brief For the fuzzer (tests/fuzz): rewrites the byte count and the checksum in the header of
/// the `.om` bytes \p bytes to match them, so that damaged bytes reach the parser behind the
/// checksum. No-op if the header's fields are not found.
void repair_stack_header(std::string& bytes);
}  // namespace detail

}  // namespace turbo
