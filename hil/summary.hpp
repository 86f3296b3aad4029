#pragma once
// The exit summary of a command as one value: ordered sections of named fields, rendered as text for
// the terminal and as JSON for scripts. Both renderings walk the same fields, so they can never
// carry different information; a new figure (or a section per bus) is one more row, not a second
// hand-written printer.
//
// Text: a section is one line, `title: field, field, ...`, its sections on the lines below, indented
// (the root's own sections are not). A count reads `12 frames`, a quantity `step 1 ms`, a text
// `label value`, and a verdict ends the line as `: value`.
// JSON: an object per section under its key, a member per field under its key (keys carry the unit,
// e.g. `step_s`); the root's fields and sections are the top level.

#include <cstdint>
#include <deque>
#include <string>
#include <variant>
#include <vector>

namespace hilemu::hil {

enum class FieldStyle { count, quantity, text, verdict };

struct SummaryField {
  std::string key;    // JSON member name
  std::string label;  // text form's words; may be empty for a text field
  std::variant<std::uint64_t, double, std::string> value;
  std::string unit;   // text only (the key says it for JSON); quantities
  int decimals = -1;  // quantities: digits after the point in the text; -1: shortest form
  FieldStyle style = FieldStyle::count;
};

class SummarySection {
 public:
  SummarySection(std::string key, std::string title);

  SummarySection& count(std::string key, std::string label, std::uint64_t value);
  SummarySection& quantity(std::string key, std::string label, double value, std::string unit, int decimals = -1);
  SummarySection& text(std::string key, std::string label, std::string value);
  SummarySection& verdict(std::string key, std::string value);
  // Appends a section and returns it (it stays valid while more are added).
  SummarySection& section(std::string key, std::string title);

  const std::string& key() const noexcept { return key_; }
  const std::string& title() const noexcept { return title_; }
  const std::vector<SummaryField>& fields() const noexcept { return fields_; }
  const std::deque<SummarySection>& sections() const noexcept { return sections_; }

  std::string render_text() const;
  std::string render_json() const;  // pretty-printed, with a final newline

 private:
  std::string key_;
  std::string title_;
  std::vector<SummaryField> fields_;
  std::deque<SummarySection> sections_;
};

// The whole summary: the root section, whose title starts the first line ("hilemu run: ...").
using Summary = SummarySection;

}  // namespace hilemu::hil
