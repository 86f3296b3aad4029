#pragma once
// The Pacejka / ADAMS property-file format (.tir) that tire data is delivered in: `[SECTION]` headers,
// `KEY = value` lines, `$` and `!` comments, quoted strings. Read into the Magic Formula 5.2 / 6.1
// coefficients of magic_formula_6_tire.hpp; unknown keys are returned as warnings (file:line), bad
// numbers and missing required keys are errors (file:line:column). A writer gives the same
// coefficients back as text, so a file can be read, written and read again unchanged (docs/model.md
// section 7, "Magic Formula 5.2 / 6.1").

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "emulator/parameter_loader.hpp"

namespace hilemu::emulator {

// A .tir file that does not load: exit status 2, like a bad preset (whose error it is).
class TirFileError : public ParameterError {
 public:
  using ParameterError::ParameterError;
};

enum class MagicFormulaVersion { mf52, mf61 };

// [MODEL] TYRESIDE: the side of the car the coefficients describe. A tire on the other side is the
// mirror image (slip angle, camber and lateral force change sign), as MF-Tyre and ADAMS mount it, so that
// the conicity and ply-steer shifts of a measured file cancel across an axle instead of pulling the car.
enum class TireSide { left, right };

// The coefficients, named as in the file (Pacejka, Tire and Vehicle Dynamics, 3rd ed., ch. 4 and
// appendix 3: the symbols of the equations). One list feeds the struct, the reader and the writer.
// X(SECTION, KEY, default): coefficients the file omits take the default (0; the scaling factors 1),
// as in the MF-Tyre convention.
// clang-format off
#define HILEMU_TIR_COEFFICIENTS(X) \
  X(DIMENSION, UNLOADED_RADIUS, 0.0) X(DIMENSION, WIDTH, 0.0) X(DIMENSION, ASPECT_RATIO, 0.0) \
  X(DIMENSION, RIM_RADIUS, 0.0) X(DIMENSION, RIM_WIDTH, 0.0) \
  X(OPERATING_CONDITIONS, INFLPRES, 0.0) X(OPERATING_CONDITIONS, NOMPRES, 0.0) \
  X(VERTICAL, FNOMIN, 0.0) X(VERTICAL, VERTICAL_STIFFNESS, 0.0) X(VERTICAL, VERTICAL_DAMPING, 0.0) \
  X(SCALING_COEFFICIENTS, LFZO, 1.0) X(SCALING_COEFFICIENTS, LCX, 1.0) X(SCALING_COEFFICIENTS, LMUX, 1.0) \
  X(SCALING_COEFFICIENTS, LEX, 1.0) X(SCALING_COEFFICIENTS, LKX, 1.0) X(SCALING_COEFFICIENTS, LHX, 1.0) \
  X(SCALING_COEFFICIENTS, LVX, 1.0) X(SCALING_COEFFICIENTS, LGAX, 1.0) X(SCALING_COEFFICIENTS, LCY, 1.0) \
  X(SCALING_COEFFICIENTS, LMUY, 1.0) X(SCALING_COEFFICIENTS, LEY, 1.0) X(SCALING_COEFFICIENTS, LKY, 1.0) \
  X(SCALING_COEFFICIENTS, LKYC, 1.0) X(SCALING_COEFFICIENTS, LKZC, 1.0) X(SCALING_COEFFICIENTS, LHY, 1.0) \
  X(SCALING_COEFFICIENTS, LVY, 1.0) X(SCALING_COEFFICIENTS, LGAY, 1.0) X(SCALING_COEFFICIENTS, LTR, 1.0) \
  X(SCALING_COEFFICIENTS, LRES, 1.0) X(SCALING_COEFFICIENTS, LGAZ, 1.0) X(SCALING_COEFFICIENTS, LXAL, 1.0) \
  X(SCALING_COEFFICIENTS, LYKA, 1.0) X(SCALING_COEFFICIENTS, LVYKA, 1.0) X(SCALING_COEFFICIENTS, LS, 1.0) \
  X(SCALING_COEFFICIENTS, LMX, 1.0) X(SCALING_COEFFICIENTS, LVMX, 1.0) X(SCALING_COEFFICIENTS, LMY, 1.0) \
  X(SCALING_COEFFICIENTS, LMP, 1.0) X(SCALING_COEFFICIENTS, LMUV, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PCX1, 0.0) X(LONGITUDINAL_COEFFICIENTS, PDX1, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PDX2, 0.0) X(LONGITUDINAL_COEFFICIENTS, PDX3, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PEX1, 0.0) X(LONGITUDINAL_COEFFICIENTS, PEX2, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PEX3, 0.0) X(LONGITUDINAL_COEFFICIENTS, PEX4, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PKX1, 0.0) X(LONGITUDINAL_COEFFICIENTS, PKX2, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PKX3, 0.0) X(LONGITUDINAL_COEFFICIENTS, PHX1, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PHX2, 0.0) X(LONGITUDINAL_COEFFICIENTS, PVX1, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PVX2, 0.0) X(LONGITUDINAL_COEFFICIENTS, PPX1, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PPX2, 0.0) X(LONGITUDINAL_COEFFICIENTS, PPX3, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PPX4, 0.0) X(LONGITUDINAL_COEFFICIENTS, RBX1, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, RBX2, 0.0) X(LONGITUDINAL_COEFFICIENTS, RBX3, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, RCX1, 0.0) X(LONGITUDINAL_COEFFICIENTS, REX1, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, REX2, 0.0) X(LONGITUDINAL_COEFFICIENTS, RHX1, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PTX1, 0.0) X(LONGITUDINAL_COEFFICIENTS, PTX2, 0.0) \
  X(LONGITUDINAL_COEFFICIENTS, PTX3, 0.0) \
  X(LATERAL_COEFFICIENTS, PCY1, 0.0) X(LATERAL_COEFFICIENTS, PDY1, 0.0) X(LATERAL_COEFFICIENTS, PDY2, 0.0) \
  X(LATERAL_COEFFICIENTS, PDY3, 0.0) X(LATERAL_COEFFICIENTS, PEY1, 0.0) X(LATERAL_COEFFICIENTS, PEY2, 0.0) \
  X(LATERAL_COEFFICIENTS, PEY3, 0.0) X(LATERAL_COEFFICIENTS, PEY4, 0.0) X(LATERAL_COEFFICIENTS, PEY5, 0.0) \
  X(LATERAL_COEFFICIENTS, PKY1, 0.0) X(LATERAL_COEFFICIENTS, PKY2, 0.0) X(LATERAL_COEFFICIENTS, PKY3, 0.0) \
  X(LATERAL_COEFFICIENTS, PKY4, 0.0) X(LATERAL_COEFFICIENTS, PKY5, 0.0) X(LATERAL_COEFFICIENTS, PKY6, 0.0) \
  X(LATERAL_COEFFICIENTS, PKY7, 0.0) X(LATERAL_COEFFICIENTS, PHY1, 0.0) X(LATERAL_COEFFICIENTS, PHY2, 0.0) \
  X(LATERAL_COEFFICIENTS, PHY3, 0.0) X(LATERAL_COEFFICIENTS, PVY1, 0.0) X(LATERAL_COEFFICIENTS, PVY2, 0.0) \
  X(LATERAL_COEFFICIENTS, PVY3, 0.0) X(LATERAL_COEFFICIENTS, PVY4, 0.0) X(LATERAL_COEFFICIENTS, PPY1, 0.0) \
  X(LATERAL_COEFFICIENTS, PPY2, 0.0) X(LATERAL_COEFFICIENTS, PPY3, 0.0) X(LATERAL_COEFFICIENTS, PPY4, 0.0) \
  X(LATERAL_COEFFICIENTS, PPY5, 0.0) X(LATERAL_COEFFICIENTS, RBY1, 0.0) X(LATERAL_COEFFICIENTS, RBY2, 0.0) \
  X(LATERAL_COEFFICIENTS, RBY3, 0.0) X(LATERAL_COEFFICIENTS, RBY4, 0.0) X(LATERAL_COEFFICIENTS, RCY1, 0.0) \
  X(LATERAL_COEFFICIENTS, REY1, 0.0) X(LATERAL_COEFFICIENTS, REY2, 0.0) X(LATERAL_COEFFICIENTS, RHY1, 0.0) \
  X(LATERAL_COEFFICIENTS, RHY2, 0.0) X(LATERAL_COEFFICIENTS, RVY1, 0.0) X(LATERAL_COEFFICIENTS, RVY2, 0.0) \
  X(LATERAL_COEFFICIENTS, RVY3, 0.0) X(LATERAL_COEFFICIENTS, RVY4, 0.0) X(LATERAL_COEFFICIENTS, RVY5, 0.0) \
  X(LATERAL_COEFFICIENTS, RVY6, 0.0) X(LATERAL_COEFFICIENTS, PTY1, 0.0) X(LATERAL_COEFFICIENTS, PTY2, 0.0) \
  X(ALIGNING_COEFFICIENTS, QBZ1, 0.0) X(ALIGNING_COEFFICIENTS, QBZ2, 0.0) X(ALIGNING_COEFFICIENTS, QBZ3, 0.0) \
  X(ALIGNING_COEFFICIENTS, QBZ4, 0.0) X(ALIGNING_COEFFICIENTS, QBZ5, 0.0) X(ALIGNING_COEFFICIENTS, QBZ6, 0.0) \
  X(ALIGNING_COEFFICIENTS, QBZ9, 0.0) X(ALIGNING_COEFFICIENTS, QBZ10, 0.0) X(ALIGNING_COEFFICIENTS, QCZ1, 0.0) \
  X(ALIGNING_COEFFICIENTS, QDZ1, 0.0) X(ALIGNING_COEFFICIENTS, QDZ2, 0.0) X(ALIGNING_COEFFICIENTS, QDZ3, 0.0) \
  X(ALIGNING_COEFFICIENTS, QDZ4, 0.0) X(ALIGNING_COEFFICIENTS, QDZ6, 0.0) X(ALIGNING_COEFFICIENTS, QDZ7, 0.0) \
  X(ALIGNING_COEFFICIENTS, QDZ8, 0.0) X(ALIGNING_COEFFICIENTS, QDZ9, 0.0) X(ALIGNING_COEFFICIENTS, QDZ10, 0.0) \
  X(ALIGNING_COEFFICIENTS, QDZ11, 0.0) X(ALIGNING_COEFFICIENTS, QEZ1, 0.0) X(ALIGNING_COEFFICIENTS, QEZ2, 0.0) \
  X(ALIGNING_COEFFICIENTS, QEZ3, 0.0) X(ALIGNING_COEFFICIENTS, QEZ4, 0.0) X(ALIGNING_COEFFICIENTS, QEZ5, 0.0) \
  X(ALIGNING_COEFFICIENTS, QHZ1, 0.0) X(ALIGNING_COEFFICIENTS, QHZ2, 0.0) X(ALIGNING_COEFFICIENTS, QHZ3, 0.0) \
  X(ALIGNING_COEFFICIENTS, QHZ4, 0.0) X(ALIGNING_COEFFICIENTS, PPZ1, 0.0) X(ALIGNING_COEFFICIENTS, PPZ2, 0.0) \
  X(ALIGNING_COEFFICIENTS, SSZ1, 0.0) X(ALIGNING_COEFFICIENTS, SSZ2, 0.0) X(ALIGNING_COEFFICIENTS, SSZ3, 0.0) \
  X(ALIGNING_COEFFICIENTS, SSZ4, 0.0)
// clang-format on

struct MagicFormulaCoefficientSet {
#define HILEMU_TIR_MEMBER(section, key, default_value) double key = default_value;
  HILEMU_TIR_COEFFICIENTS(HILEMU_TIR_MEMBER)
#undef HILEMU_TIR_MEMBER
  MagicFormulaVersion version = MagicFormulaVersion::mf61;
  int fittyp = 61;  // [MODEL] FITTYP as given: 61/62 MF 6.1, 5/6/21/52 MF 5.x (6 for PROPERTY_FILE_FORMAT = 'PAC2002')
  TireSide side = TireSide::left;  // [MODEL] TYRESIDE, MF-Tyre's default LEFT when the file omits it

  bool operator==(const MagicFormulaCoefficientSet&) const = default;
};

struct TirFile {
  MagicFormulaCoefficientSet coefficients;
  std::vector<std::string> warnings;  // "file:line: warning: ...", in file order
  std::string text;                   // the bytes read (a recording keeps their digest)
};

// A .tir file larger than this is refused before it is read: the real ones are a few kB.
inline constexpr std::uintmax_t max_tir_file_bytes = std::uintmax_t{16} << 20;

// `source_name` names the text in messages. Throws TirFileError.
TirFile parse_tir(std::string_view text, const std::string& source_name);
// Reads a regular file of at most max_tir_file_bytes (a device, FIFO or huge file is refused at once).
TirFile read_tir_file(const std::filesystem::path& file);
// A .tir text that parse_tir reads back to exactly `coefficients` (every number with 17 digits).
std::string write_tir(const MagicFormulaCoefficientSet& coefficients);

}  // namespace hilemu::emulator
