#pragma once
// One error base for everything a user can get wrong, carrying the exit status the program ends
// with, so that no command decides its own status per exception type. The contract (README "Exit
// status"):
//   0  done (and, for a check, nothing found)
//   1  done, and the verdict is negative: replay --check found differences, a recording is incomplete
//   2  could not do what was asked: bad usage (option, value), a file that is missing, does not load
//      or cannot be written, an interface that cannot be opened, out of memory
// Verdicts are returned, not thrown; every exception type derives from Error with status 2.

#include <exception>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hilemu {

enum class ExitStatus : int {
  success = 0,
  check_failed = 1,
  usage_or_input_error = 2,
};

constexpr int exit_code(ExitStatus status) noexcept { return static_cast<int>(status); }

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, ExitStatus status = ExitStatus::usage_or_input_error)
      : std::runtime_error(message), status_(status) {}
  ExitStatus status() const noexcept { return status_; }
  int exit_status() const noexcept { return exit_code(status_); }

 private:
  ExitStatus status_;
};

// Bad usage the option parser cannot see (a value out of range, options that exclude each other).
class UsageError : public Error {
 public:
  using Error::Error;
};

// Writes what `error` says to `out` and returns the program's exit status. A message whose first
// line is already a diagnostic (`where: error: what`) is written as is; any other message as
// `<program>: error: <message>`. hilemu::Error gives its own status; std::bad_alloc is reported as
// out of memory and any other exception as an error, both with status 2.
int report_error(std::exception_ptr error, std::string_view program, std::ostream& out);

}  // namespace hilemu
