// Error types with the exit status they map to at the command line.
#pragma once

#include <stdexcept>
#include <string>

namespace mice {

/// Bad input from a user: a malformed file, an out-of-range option, an unknown name.
/// The message names the problem and where it is. The CLI exits with status 2.
class InputError : public std::runtime_error {
 public:
  /// `where` names the file, field or option; `what` says what is wrong with it.
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what) {}
};

/// A numerical procedure that could not reach its guaranteed accuracy (exit status 1).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit statuses of the `mice` command.
enum ExitStatus : int { kExitOk = 0, kExitCheckFailed = 1, kExitBadInput = 2 };

}  // namespace mice
