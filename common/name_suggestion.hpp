#pragma once
// "Did you mean ...?" for names typed by people (mapping files, presets, the command line): the
// closest existing names. One rule for every layer, so that a typo gets the same suggestions
// wherever it is made; each caller words the sentence itself. Setup-time only; it allocates.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hilemu::common {

// Optimal string alignment distance (Levenshtein plus adjacent transpositions), case-insensitive.
std::size_t edit_distance(std::string_view a, std::string_view b);

// Collects the candidates that are plausible typos of `typed`: at most a third of the longer name
// (and at least 2) edits away, or starting with `typed` (3 characters or more; counted as 1 edit).
class NameSuggester {
 public:
  explicit NameSuggester(std::string_view typed);
  void consider(std::string_view candidate);
  // Up to `count` of them, closest first (ties in the order they were considered), no repeats.
  std::vector<std::string> best(std::size_t count = 3) const;

 private:
  struct Scored {
    std::size_t distance;
    std::size_t order;
    std::string name;
  };
  std::string typed_;
  std::vector<Scored> scored_;
};

// The same for a list of candidates.
std::vector<std::string> closest_names(std::string_view typed, const std::vector<std::string>& candidates,
                                       std::size_t count = 3);

}  // namespace hilemu::common
