#pragma once
// DBC files carry no declared encoding: Vector tools write Windows-1252, newer generators UTF-8. The
// database keeps every string as the bytes of the file (lossless); these helpers make them printable.

#include <string>
#include <string_view>

namespace hilemu::dbc {

bool is_valid_utf8(std::string_view bytes) noexcept;

// Every byte read as Windows-1252 (unassigned bytes become U+FFFD), whatever the input.
std::string windows_1252_to_utf8(std::string_view bytes);

// UTF-8 text for display: valid UTF-8 is returned unchanged, anything else is read as Windows-1252
// (a superset of Latin-1 in the printable range; its five unassigned bytes become U+FFFD).
std::string to_utf8(std::string_view bytes);

}  // namespace hilemu::dbc
