#pragma once
// A scenario as a sequence of runs, each a manoeuvre from a reset vehicle, where a run may depend on
// the results of the runs before it (FMVSS 126: the sine-with-dwell amplitudes come from the A that
// the slowly-increasing-steer runs found). A scenario of one run is a series of one. Driven run by run
// by whoever steps the model, so the SAME series code runs offline (run_scenario: `hilemu scenario`)
// and live (hil/session.hpp: `hilemu run --scenario`, where the vehicle is reset between runs inside
// the process, and its replay):
//
//   while (const SeriesRun* run = series.next()) {   // nullptr: complete, or stopped (error())
//     ... drive run->manoeuvre from vehicle.reset(run->manoeuvre.initial_speed), record it ...
//     series.finished(recording);                      // analyses the run
//   }
//   series.summarise(summary);                         // metrics, tables, verdict

#include <memory>
#include <string>

#include "emulator/manoeuvres/manoeuvre.hpp"
#include "emulator/manoeuvres/runner.hpp"
#include "emulator/manoeuvres/summary.hpp"

namespace hilemu::emulator::manoeuvres {

struct SeriesRun {
  std::string name;  // e.g. "swd_ccw_03": the run's CSV name offline; one-run scenarios: the scenario's
  Manoeuvre manoeuvre;
};

class Series {
 public:
  virtual ~Series() = default;
  // The next run, or nullptr when there is none. The run stays valid (and in place) until the next call.
  virtual const SeriesRun* next() = 0;
  // The recording of the run next() returned last, after its last step.
  virtual void finished(const Recording& recording) = 0;
  // Set when the series stopped before its end (e.g. A could not be found): why, for the user.
  virtual const std::string& error() const = 0;
  // The result of the runs finished so far: metrics, tables, verdict (Summary::passed when the
  // scenario has a criterion).
  virtual void summarise(Summary& summary) const = 0;
  // Runs finished so far.
  virtual std::size_t runs_finished() const = 0;
};

}  // namespace hilemu::emulator::manoeuvres
