#pragma once
/// \file error.h
/// \brief The exceptions libturbo throws. Library code never prints and never exits: it throws
/// one of these, and each tool catches them once in `main` and maps them to an exit status.

#include <stdexcept>
#include <string>
#include <utility>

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

/// \brief An option is out of range: `field()` names it as "Struct::member" (e.g.
/// "SourceOptions::layers"), `problem()` says what is wrong ("must be between 2 and 100000 (got
/// 1)"); the message is the two together. The tools name the option by its flag instead.
class InvalidOptionError : public InvalidInputError {
public:
    InvalidOptionError(std::string field, std::string problem)
        : InvalidInputError(field + " " + problem), field_(std::move(field)), problem_(std::move(problem)) {}
    const std::string& field() const { return field_; }
    const std::string& problem() const { return problem_; }

private:
    std::string field_, problem_;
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
