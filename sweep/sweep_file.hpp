#pragma once
// A sweep file (docs/sweeps.md): a base case and the variations that expand it into N cases. The base
// case is either a scenario (hilemu scenario) on a vehicle preset, with its options, road and driver,
// or a set of recordings, each replayed with --check (a regression set). The variations are
// parameters, each with a list of levels (values, a range, percentages of the base value) or, for a
// Latin hypercube, an interval; the design says how the levels combine. Every problem is reported
// as `file:line:column: error: ...`.

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "emulator/manoeuvres/scenarios.hpp"

namespace hilemu::sweep {

// A sweep file or a sweep directory that cannot be used: exit status 2.
class SweepError : public Error {
 public:
  using Error::Error;
};

// The largest sweep file read (a few kilobytes describe 100 000 cases): a FIFO, /dev/zero or a wrong
// file named as one is refused at once instead of read until memory runs out.
inline constexpr std::uint64_t max_sweep_file_bytes = std::uint64_t{4} << 20;  // 4 MiB

// The most cases one sweep file may expand to (docs/sweeps.md, "Limits"): a sweep that large is a
// typo in a range far more often than a plan, and the plan is held in memory whole.
inline constexpr std::size_t max_cases = 100000;

enum class Design {
  factorial,       // every combination of the levels, the first parameter varying slowest
  one_at_a_time,   // the base case, then each parameter alone at each of its levels (seed 001's study)
  latin_hypercube  // `samples` cases, each parameter's interval cut into `samples` strata, one sample each
};
const char* design_name(Design design);

struct Location {
  long line = 0;
  long column = 0;
};

enum class ParameterKind {
  vehicle,  // a key of the preset (chassis.cg_height_m), or a derived one (sweep/vehicle_override.hpp)
  option    // a scenario option: options.NAME
};

struct ParameterSpec {
  std::string name;  // resolved: "chassis.cg_height_m", "options.speed"
  ParameterKind kind = ParameterKind::vehicle;
  Location location;             // of its `name` in the file
  std::vector<double> values;    // levels given as values or a range (in the preset's unit)
  std::vector<double> percents;  // levels given as percentages of the base value
  double minimum = std::numeric_limits<double>::quiet_NaN();  // latin_hypercube: the interval
  double maximum = std::numeric_limits<double>::quiet_NaN();
};

struct BaseCase {
  std::string scenario;  // empty for a regression set
  std::string vehicle;   // preset name or .toml path (relative paths: from the sweep file's folder)
  std::string road;
  std::string driver = "seed001";
  std::string tire;
  std::string model;
  double step = 0.001;
  emulator::manoeuvres::OptionValues options;
  std::vector<std::string> metrics;  // which of the scenario's metrics to report; empty: all
  std::vector<std::string> replay;   // recordings or glob patterns (relative: from the sweep file's folder)
  Location replay_location;
};

struct SweepFile {
  std::filesystem::path path;  // as given
  std::string text;            // the file's bytes (copied to DIR/sweep.toml)
  std::string name;
  std::string description;
  Design design = Design::factorial;
  std::size_t samples = 0;  // latin_hypercube
  std::uint64_t seed = 1;   // latin_hypercube
  Location design_location;
  BaseCase base;
  std::vector<ParameterSpec> parameters;
  // A path of the file, as the case runner opens it: relative ones from the file's folder.
  std::filesystem::path resolve(const std::string& path) const;
  // "FILE:LINE:COLUMN: error: MESSAGE"
  std::string located(Location where, const std::string& message) const;
};

// Reads and checks a sweep file: syntax, keys (unknown ones with the closest name), the scenario and
// its options, the parameter names (the closest valid name for an unknown one), empty ranges. The
// expansion (and the case limit) is plan.hpp's. Throws SweepError.
SweepFile load_sweep_file(const std::filesystem::path& file);
SweepFile parse_sweep_file(const std::string& text, const std::filesystem::path& file);

}  // namespace hilemu::sweep
