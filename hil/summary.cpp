#include "hil/summary.hpp"

#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace hilemu::hil {
namespace {

// Texts come from inputs too (a marker's text, a fault's name from a control command): their control
// characters are written as \xHH, so that an escape sequence or a newline in them cannot reach the
// terminal as one or break the summary's one line per section.
std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      out += fmt::format("\\x{:02x}", byte);
    } else {
      out += c;
    }
  }
  return out;
}

std::string value_text(const SummaryField& field) {
  if (const auto* count = std::get_if<std::uint64_t>(&field.value)) return std::to_string(*count);
  if (const auto* number = std::get_if<double>(&field.value)) {
    return field.decimals < 0 ? fmt::format("{:g}", *number) : fmt::format("{:.{}f}", *number, field.decimals);
  }
  return printable(std::get<std::string>(field.value));
}

std::string field_text(const SummaryField& field) {
  const std::string value = value_text(field);
  switch (field.style) {
    case FieldStyle::count:
      return value + " " + field.label;
    case FieldStyle::quantity:
      return field.label + " " + value + (field.unit.empty() ? "" : " " + field.unit);
    case FieldStyle::text:
    case FieldStyle::verdict:
      return field.label.empty() ? value : field.label + " " + value;
  }
  return value;
}

void append_text(const SummarySection& section, int indent, int child_indent, std::string& text) {
  std::string line(static_cast<std::size_t>(indent) * 2, ' ');
  line += printable(section.title()) + ":";
  const char* separator = " ";
  for (const SummaryField& field : section.fields()) {
    if (field.style == FieldStyle::verdict) {
      line += ": " + field_text(field);
      separator = ", ";
      continue;
    }
    line += separator + field_text(field);
    separator = ", ";
  }
  text += line + "\n";
  for (const SummarySection& child : section.sections()) append_text(child, child_indent, child_indent + 1, text);
}

nlohmann::ordered_json to_json(const SummarySection& section) {
  nlohmann::ordered_json json = nlohmann::ordered_json::object();
  for (const SummaryField& field : section.fields()) {
    std::visit([&](const auto& value) { json[field.key] = value; }, field.value);
  }
  for (const SummarySection& child : section.sections()) json[child.key()] = to_json(child);
  return json;
}

}  // namespace

SummarySection::SummarySection(std::string key, std::string title) : key_(std::move(key)), title_(std::move(title)) {}

SummarySection& SummarySection::count(std::string key, std::string label, std::uint64_t value) {
  fields_.push_back({std::move(key), std::move(label), value, "", -1, FieldStyle::count});
  return *this;
}

SummarySection& SummarySection::quantity(std::string key, std::string label, double value, std::string unit,
                                         int decimals) {
  fields_.push_back({std::move(key), std::move(label), value, std::move(unit), decimals, FieldStyle::quantity});
  return *this;
}

SummarySection& SummarySection::text(std::string key, std::string label, std::string value) {
  fields_.push_back({std::move(key), std::move(label), std::move(value), "", -1, FieldStyle::text});
  return *this;
}

SummarySection& SummarySection::verdict(std::string key, std::string value) {
  fields_.push_back({std::move(key), "", std::move(value), "", -1, FieldStyle::verdict});
  return *this;
}

SummarySection& SummarySection::section(std::string key, std::string title) {
  return sections_.emplace_back(std::move(key), std::move(title));
}

std::string SummarySection::render_text() const {
  std::string text;
  append_text(*this, 0, 0, text);
  return text;
}

std::string SummarySection::render_json() const { return to_json(*this).dump(2) + "\n"; }

}  // namespace hilemu::hil
