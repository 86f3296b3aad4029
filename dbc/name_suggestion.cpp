#include "dbc/name_suggestion.hpp"

#include "common/name_suggestion.hpp"
#include "dbc/database.hpp"

namespace hilemu::dbc {

std::vector<std::string> suggest_message_names(const Database& database, std::string_view wanted, std::size_t count) {
  common::NameSuggester suggester(wanted);
  for (const Message& message : database.messages()) suggester.consider(message.name());
  return suggester.best(count);
}

std::vector<std::string> suggest_signal_names(const Message& message, std::string_view wanted, std::size_t count) {
  common::NameSuggester suggester(wanted);
  for (const Signal& signal : message.signals()) suggester.consider(signal.name());
  return suggester.best(count);
}

}  // namespace hilemu::dbc
