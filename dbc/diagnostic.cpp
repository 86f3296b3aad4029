#include "dbc/diagnostic.hpp"

namespace hilemu::dbc {

std::string_view to_string(Severity severity) { return severity == Severity::error ? "error" : "warning"; }

std::string to_string(const Diagnostic& diagnostic) {
  std::string text = diagnostic.file;
  if (diagnostic.location.line != 0) {
    text += ':' + std::to_string(diagnostic.location.line);
    if (diagnostic.location.column != 0) text += ':' + std::to_string(diagnostic.location.column);
  }
  text += ": ";
  text += to_string(diagnostic.severity);
  text += ": ";
  text += diagnostic.message;
  return text;
}

}  // namespace hilemu::dbc
