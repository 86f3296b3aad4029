#pragma once
// The expansion of a sweep file into cases 0..N-1 (docs/sweeps.md, "Designs"): the same file (and the
// same presets and recordings on disk) gives the same cases in the same order on every machine, so a
// case is known by its index alone: what `hilemu sweep case --index I` and a cluster task rely on.

#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "sweep/sweep_file.hpp"

namespace hilemu::sweep {

struct Assignment {
  std::string name;  // a parameter's full name
  double value = 0.0;
};

struct Case {
  std::size_t index = 0;
  std::vector<Assignment> parameters;  // every parameter of the file, in its order, with this case's value
  std::string recording;               // regression set: the recording, as the plan names it
  std::string varied;                  // one_at_a_time: the parameter moved off its base (empty: the base case)
  double percent = std::numeric_limits<double>::quiet_NaN();  // one_at_a_time, percent levels: how far
};

class Plan {
 public:
  // Resolves the base values (the preset's, the scenario's defaults), the recordings (globs sorted
  // bytewise) and every case. Throws SweepError with the file's location: a percentage of a value the
  // preset does not set, a pattern that matches no recording, more than max_cases cases.
  static Plan expand(const SweepFile& file);

  std::size_t size() const { return cases_.size(); }
  const Case& at(std::size_t index) const { return cases_.at(index); }
  const std::vector<Assignment>& base() const { return base_; }  // the base value of each parameter
  const std::vector<Case>& cases() const { return cases_; }
  const std::string& name() const { return name_; }
  Design design() const { return design_; }
  bool regression() const { return regression_; }

  // `key=value key=value` (recording=PATH for a regression case), values as number_text.
  std::string describe(const Case& sweep_case) const;
  // The plan as JSON (DIR/plan.json, `sweep plan --json`): name, design, count, parameters with
  // their base values, and every case. Deterministic text.
  std::string json() const;

 private:
  std::string name_;
  Design design_ = Design::factorial;
  bool regression_ = false;
  std::vector<Assignment> base_;
  std::vector<Case> cases_;
};

// The preset file the base case names: a path (with '/' or ending in .toml) from the sweep file's
// folder, else a shipped preset name (hil/data_directories.hpp). Throws SweepError.
std::filesystem::path vehicle_preset_file(const SweepFile& file);

// Parses "3,7,10-12" into indices (sorted, without repeats); each must be below `count`. Throws UsageError.
std::vector<std::size_t> parse_index_list(const std::string& text, std::size_t count);

}  // namespace hilemu::sweep
