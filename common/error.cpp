#include "common/error.hpp"

#include <new>
#include <ostream>

namespace hilemu {
namespace {

bool is_diagnostic(std::string_view message) {
  const std::string_view first_line = message.substr(0, message.find('\n'));
  return first_line.find(": error: ") != std::string_view::npos;
}

void write_message(std::ostream& out, std::string_view program, std::string_view message) {
  if (is_diagnostic(message)) {
    out << message;
  } else if (message.starts_with("error: ")) {
    out << program << ": " << message;
  } else {
    out << program << ": error: " << message;
  }
  if (message.empty() || message.back() != '\n') out << '\n';
}

}  // namespace

int report_error(std::exception_ptr error, std::string_view program, std::ostream& out) {
  try {
    std::rethrow_exception(error);
  } catch (const Error& failure) {
    write_message(out, program, failure.what());
    return failure.exit_status();
  } catch (const std::bad_alloc&) {
    write_message(out, program, "out of memory (an input asks for more than this machine has)");
  } catch (const std::exception& failure) {
    write_message(out, program, failure.what());
  } catch (...) {
    write_message(out, program, "unknown failure");
  }
  return exit_code(ExitStatus::usage_or_input_error);
}

}  // namespace hilemu
