// A helper shared by the module tests: the message of the InputError that `f` throws.
#pragma once

#include <functional>
#include <string>

#include "lib/error.hpp"

namespace mice::test {

/// The what() of the InputError thrown by `f`, or "(no error)" when it returns.
inline std::string input_error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace mice::test
