#pragma once
/// \file atomic_file.h
/// \brief Writing a result file all or nothing.

#include <functional>
#include <iosfwd>
#include <string>

namespace turbo {

/// \brief Writes \p path through a temporary file beside it, renamed over \p path only when
/// \p write returned and the stream is good. If \p write throws, or writing fails, the
/// temporary file is removed, an existing \p path is left untouched, and the exception (or an
/// IOError) propagates.
/// \throw IOError if the folder does not exist or the file cannot be written.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace turbo
