#include "hil/faults/fault_report.hpp"

namespace hilemu::hil::faults {

void add_fault_section(Summary& summary, const Session& session) {
  const FaultStage& stage = session.faults();
  if (stage.empty()) return;
  const double step_s = static_cast<double>(session.step().count()) / 1e9;
  const std::vector<FaultStatus> faults = stage.status();
  SummarySection& section = summary.section("faults", "faults");
  const UnlistedFaults& unlisted = stage.unlisted();
  section.count("count", "faults", faults.size() + unlisted.count)
      .quantity("seed", "seed", static_cast<double>(stage.seed()), "");
  if (unlisted.count > 0) {
    section.section("not_listed", "earlier, not listed")
        .count("count", "faults", unlisted.count)
        .count("frames_affected", "frames affected", unlisted.frames_affected);
  }
  for (const FaultStatus& fault : faults) {
    SummarySection& entry = section.section(fault.name, fault.name);
    entry.text("kind", "", std::string(to_string(fault.kind)))
        .text("target", "on", fault.target)
        .quantity("start_s", "from", static_cast<double>(fault.start) * step_s, "s");
    if (fault.end != open_end) entry.quantity("end_s", "to", static_cast<double>(fault.end) * step_s, "s");
    entry.count("frames_affected", "frames affected", fault.frames_affected);
    if (fault.cleared) entry.text("cleared", "", "cleared");
  }
}

}  // namespace hilemu::hil::faults
