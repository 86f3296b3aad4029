#pragma once
// "Did you mean ...?" for message and signal names of a database (mapping files, `hilemu dbc
// encode`): the closest names it has, by the one rule of common/name_suggestion.hpp.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hilemu::dbc {

class Database;
class Message;

std::vector<std::string> suggest_message_names(const Database& database, std::string_view wanted,
                                               std::size_t count = 3);
std::vector<std::string> suggest_signal_names(const Message& message, std::string_view wanted, std::size_t count = 3);

}  // namespace hilemu::dbc
