#pragma once
// "Did you mean ...?" for names typed by people (mapping files, the command line): the closest
// existing names by edit distance, ignoring case. Setup-time only; it allocates.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hilemu::dbc {

class Database;
class Message;

class NameSuggester {
 public:
  explicit NameSuggester(std::string_view wanted);
  void consider(std::string_view candidate);
  // Up to `count` candidates close enough to be a plausible typo, best first (ties in the order
  // they were considered).
  std::vector<std::string> best(std::size_t count = 3) const;

 private:
  struct Scored {
    std::size_t distance;
    std::size_t order;
    std::string name;
  };
  std::string wanted_;
  std::vector<Scored> scored_;
};

// Optimal string alignment distance (Levenshtein plus adjacent transpositions), case-insensitive.
std::size_t edit_distance(std::string_view a, std::string_view b);

std::vector<std::string> suggest_message_names(const Database& database, std::string_view wanted,
                                               std::size_t count = 3);
std::vector<std::string> suggest_signal_names(const Message& message, std::string_view wanted, std::size_t count = 3);

}  // namespace hilemu::dbc
