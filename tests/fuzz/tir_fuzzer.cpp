// libFuzzer target: any bytes as a Pacejka .tir file (docs/model.md section 7). A file that does not
// load must be refused with a TirFileError (located); one that loads must write back to text that
// reads to the same coefficients, and a Magic Formula 5.2 / 6.1 tire built from it must evaluate at a
// few slips, loads and cambers on all four wheels (the other side mirrored; MF 6.1 also with its
// aligning moment). The values are not checked: a degenerate coefficient set can make the formula
// non-finite, which the vehicle's model fault latches (docs/mapping.md, "Model fault"). A crash, an
// abort, undefined behaviour or any other exception is a finding.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "emulator/tires/magic_formula_6_tire.hpp"
#include "emulator/tires/tir_file.hpp"

using namespace hilemu;

namespace {

void check(bool condition) {
  if (!condition) std::abort();
}

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text{reinterpret_cast<const char*>(data), size};
  emulator::TirFile file;
  try {
    file = emulator::parse_tir(text, "fuzz.tir");
  } catch (const emulator::TirFileError&) {
    return 0;
  }
  check(emulator::parse_tir(emulator::write_tir(file.coefficients), "written.tir").coefficients == file.coefficients);
  emulator::TireParameters parameters;
  parameters.model = emulator::TireModelKind::magic_formula_6;
  parameters.tir = std::make_shared<const emulator::MagicFormulaCoefficientSet>(file.coefficients);
  const emulator::MagicFormula6Tire tire{parameters};
  for (double load : {0.0, 500.0, 5000.0, 12000.0}) {
    for (double slip : {-1.0, -0.1, 0.0, 0.05, 0.5}) {
      emulator::TireInput input = emulator::TireInput::from_slip(slip, -0.5 * slip, load, 0.8);
      input.camber = 0.5 * slip;
      for (std::size_t wheel = 0; wheel < emulator::wheel::count; ++wheel) {
        const emulator::TireForces forces = tire.evaluate_on_wheel(input, wheel);
        check(!(load == 0.0) || (forces.longitudinal == 0.0 && forces.lateral == 0.0));  // no load, no force
        // The carcass never clips the steady force away (the limit is at least its resultant, as rounded).
        const double resultant = std::sqrt(forces.longitudinal * forces.longitudinal + forces.lateral * forces.lateral);
        check(!(tire.force_limit(input, forces) < resultant));
        // An MF 6.1 file's aligning moment (tires.aligning_torque = "tir") comes with the same forces.
        if (file.coefficients.version == emulator::MagicFormulaVersion::mf61) {
          emulator::TireAligning aligning;
          const emulator::TireForces with = tire.evaluate_with_aligning(input, wheel, aligning);
          check(same(with.longitudinal, forces.longitudinal) && same(with.lateral, forces.lateral));
        }
      }
    }
  }
  return 0;
}
