#pragma once
// What the DBC loader has to say about a file: errors (the database is not usable) and warnings
// (something questionable that real databases contain; the rest of the file is usable). Every
// diagnostic carries `file:line:column` so that an engineer can jump to the offending statement.

#include <cstdint>
#include <string>
#include <string_view>

namespace hilemu::dbc {

enum class Severity : std::uint8_t { warning, error };

// 1-based line and column (column counts bytes, a tab is one column); 0 means "not in the file".
struct SourceLocation {
  std::uint32_t line = 0;
  std::uint32_t column = 0;
  friend bool operator==(const SourceLocation&, const SourceLocation&) = default;
};

// A stable classification of diagnostics, so that callers and tests need not match message text.
enum class DiagnosticCode : std::uint8_t {
  cannot_read_file,
  syntax,                        // the statement does not follow the grammar
  too_many_errors,               // the loader stopped reporting
  invalid_value,                 // a number or value that cannot be used (e.g. signal length 0)
  missing_semicolon,             // `CM_ ...` or `VAL_ ...` not closed by `;`
  number_without_leading_digit,  // `.25`
  name_starts_with_digit,        // `2017_5`, not allowed by the grammar
  comment_without_signal_name,   // `CM_ SG_ 304 "..."`
  comment_without_object_type,   // `CM_ 145 "..."`
  standard_id_above_11_bits,     // no bit 31, but an id above 0x7FF: taken as a 29-bit id
  id_above_29_bits,              // an id that no CAN frame can carry
  duplicate_message_id,
  duplicate_name,
  signal_outside_payload,  // a signal that does not fit its message
  overlapping_signals,
  undefined_multiplexer,  // multiplexed signal without a usable multiplexer or value
  unknown_reference,      // CM_/BA_/VAL_/... naming an object that does not exist
  attribute_mismatch,     // BA_ value that does not fit its BA_DEF_, or no BA_DEF_
  questionable_signal,    // factor 0, minimum above maximum, float of the wrong length
  questionable_message,   // length not usable for CAN / CAN FD
  unsupported_statement,  // statement understood but not modelled (skipped)
  empty_database,         // a file without any message (BO_): nothing to decode or encode
  line_comment,           // `// ...` outside a string: skipped (not DBC syntax, but written by some tools)
  long_name,              // System...LongSymbol: a long name that cannot replace the short one
  unquoted_string,        // BA_ value written as a bare word (Vector's tools): read as the string
};

struct Diagnostic {
  Severity severity = Severity::warning;
  DiagnosticCode code = DiagnosticCode::syntax;
  std::string file;
  SourceLocation location;
  std::string message;
};

// `file:line:column: warning: message` (the compiler convention that editors and CI understand).
std::string to_string(const Diagnostic& diagnostic);
std::string_view to_string(Severity severity);

}  // namespace hilemu::dbc
