#pragma once
// The message of the InputError a call throws: what the unit tests of bad input check.
#include <functional>
#include <string>

#include "usvs/Error.h"

namespace usvs::test {

/** The message of the InputError that \p f throws, "" when it throws none. */
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace usvs::test
