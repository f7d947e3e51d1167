#pragma once
/// \file error.h
/// \brief The exceptions libturbo throws. Library code never prints and never exits: it throws
/// one of these, and each tool catches them once in `main` and maps them to an exit status.

#include <stdexcept>
#include <string>

namespace turbo {

/// \brief Base of every libturbo exception.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// \brief The input (a file, an option, a parameter) is malformed or out of range.
/// Tools exit with status 1. The message names the file and line or the entity.
class InvalidInputError : public Error {
public:
    using Error::Error;
};

/// \brief A file could not be opened, read or written. Tools exit with status 1.
class IOError : public Error {
public:
    using Error::Error;
};

/// \brief The method could not produce a valid result from valid input (a folded O-grid, an
/// inverted cell that could not be repaired). Tools exit with status 2; the message names the
/// layer and the cell.
class MeshingError : public Error {
public:
    using Error::Error;
};

}  // namespace turbo
