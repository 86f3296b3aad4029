#pragma once
// Numbers as text in the sweep's outputs (plan, result.json, the report): the shortest text that
// reads back to the same double (std::to_chars), so a report is byte-identical whoever formats it
// and a value survives result.json -> report unchanged. NaN is "nan" in text and null in JSON.

#include <string>

namespace hilemu::sweep {

std::string number_text(double value);             // shortest round trip; "nan", "inf", "-inf"
std::string json_number(double value);             // the same, null for NaN and infinities
std::string json_string(const std::string& text);  // a JSON string literal, escaped

}  // namespace hilemu::sweep
