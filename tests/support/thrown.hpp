// What a call throws, for the tests of refusals: the error itself, or its message.
#pragma once

#include <catch2/catch.hpp>
#include <string>

#include "core/common/error.hpp"

namespace omni::test {

/// The FormatError `read()` throws; the test fails when it throws none (`what` names the input).
template <class Read>
FormatError format_error(const std::string& what, const Read& read) {
  try {
    read();
  } catch (const FormatError& e) {
    return e;
  }
  FAIL("no FormatError for " << what);
  return FormatError("", "", "");
}

/// The message of the `E` that `call()` throws; "" when it throws none.
template <class E, class Call>
std::string error_message(const Call& call) {
  try {
    call();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace omni::test
