#pragma once
/** \file Error.h
 *  Errors of bad input: a file, a key and what was expected (exit status 2). */
#include <stdexcept>
#include <string>

namespace usvs {

/** Bad input from a user: config file, command-line argument or data file.
 *  The programs print what() on stderr and exit with status 2. */
class InputError : public std::runtime_error {
 public:
  /** \param where file, key or argument at fault (e.g. "config/a.yaml: servo.gain")
   *  \param expected what a valid value looks like
   *  \param got what was found (may be empty) */
  InputError(const std::string& where, const std::string& expected, const std::string& got = "")
      : std::runtime_error(where + ": expected " + expected + (got.empty() ? "" : ", got " + got)) {}
};

}  // namespace usvs
