#include "emulator/tires/tir_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace hilemu::emulator {
namespace {

struct CoefficientField {
  std::string_view section;
  std::string_view key;
  double MagicFormulaCoefficientSet::*member;
};

const std::vector<CoefficientField>& coefficient_fields() {
#define HILEMU_TIR_FIELD(section, key, default_value) {#section, #key, &MagicFormulaCoefficientSet::key},
  static const std::vector<CoefficientField> fields{HILEMU_TIR_COEFFICIENTS(HILEMU_TIR_FIELD)};
#undef HILEMU_TIR_FIELD
  return fields;
}

// Keys of the format this model reads but does not use (the vertical model beyond the stiffness, the
// simulation controls): accepted without a warning. docs/model.md section 7 lists what is not modelled.
const std::map<std::string_view, std::set<std::string_view>>& accepted_unused_keys() {
  static const std::map<std::string_view, std::set<std::string_view>> keys{
      {"MDI_HEADER", {"FILE_TYPE", "FILE_VERSION", "FILE_FORMAT"}},
      // PRESSURE: any unit, the formula reads only the ratio of INFLPRES to NOMPRES.
      {"UNITS", {"LENGTH", "FORCE", "ANGLE", "MASS", "TIME", "PRESSURE"}},
      {"MODEL",
       {"PROPERTY_FILE_FORMAT", "FITTYP", "TYRESIDE", "LONGVL", "VXLOW", "ROAD_INCREMENT", "ROAD_DIRECTION", "USE_MODE",
        "MFSAFE1", "MFSAFE2", "MFSAFE3", "TYPE", "USER_SUB_ID", "N_TIRE_STATES", "HMAX_LOCAL", "TIME_SWITCH_INTEG",
        // MF-Tyre's solver switches (FE_METHOD, which changes the combined slip, is warned when on).
        "BELT_DYNAMICS", "CONTACT_MODEL", "LOCAL_SOLVER", "LOCAL_SOLVER_HP", "FE_METHOD"}},
      {"VERTICAL", {"BREFF",          "DREFF",        "FREFF",        "Q_RE0",        "Q_V1",
                    "Q_V2",           "Q_FZ1",        "Q_FZ2",        "Q_FZ3",        "Q_FCX",
                    "Q_FCY",          "Q_FCY2",       "Q_CAM",        "Q_CAM1",       "Q_CAM2",
                    "Q_CAM3",         "Q_FYS1",       "Q_FYS2",       "Q_FYS3",       "PFZ1",
                    "BOTTOM_OFFST",   "BOTTOM_STIFF", "MC_CONTOUR_A", "MC_CONTOUR_B", "DYNAMIC_STIFFNESS",
                    "DYNAMIC_DAMPING"}},
      {"OPERATING_CONDITIONS", {}},
      {"DIMENSION", {"BOTTOMING_RADIUS"}},
      {"SCALING_COEFFICIENTS", {"LSGKP", "LSGAL", "LGYR", "LCZ", "LMUX_STAR", "LMUY_STAR"}},
      // PTX4, PTY3: low-speed damping of MF-Tyre's relaxation model (the preset's relaxation is used).
      {"LONGITUDINAL_COEFFICIENTS", {"PTX4"}},
      {"LATERAL_COEFFICIENTS", {"PTY3"}},
      // QPZ1, QPZ2: the aligning moment's pressure terms of MF 6.2 (PPZ1, PPZ2 are 6.1's).
      {"ALIGNING_COEFFICIENTS", {"QBZ7", "QBZ8", "QDZ5", "QTZ1", "MBELT", "QPZ1", "QPZ2"}},
  };
  return keys;
}

// Scaling factors of effects this model does not compute (camber stiffness of PAC2002's LKG, the
// inflation pressure's LIP): accepted without a warning at 1, their neutral value; another value is
// warned, since it would change nothing here.
const std::set<std::string_view>& neutral_scaling_keys() {
  static const std::set<std::string_view> keys{"LKG", "LIP"};
  return keys;
}

// Coefficients that only MF 6.1 has (pressure, the camber of the combined-slip weights, 6.1's
// cornering-stiffness, curvature and aligning-moment camber terms): an MF 5.2 file that gives one not zero was written
// for another formula, and the 5.2 formula does not use it (warned at its line).
const std::set<std::string_view>& mf61_only_keys() {
  static const std::set<std::string_view> keys{"PPX1", "PPX2", "PPX3", "PPX4", "PPY1",  "PPY2", "PPY3",
                                               "PPY4", "PPY5", "PPZ1", "PPZ2", "RBX3",  "RBY4", "PKY5",
                                               "PKY6", "PKY7", "PEY5", "QBZ6", "QDZ10", "QDZ11"};
  return keys;
}

// Sections of the format that describe what this model does not compute (overturning and rolling
// moments, turn slip, the contact patch, the fitted ranges, the tire's own mass): their contents are
// ignored with one warning per section.
const std::set<std::string_view>& ignored_sections() {
  static const std::set<std::string_view> sections{"SHAPE",
                                                   "INERTIA",
                                                   "OVERTURNING_COEFFICIENTS",
                                                   "ROLLING_COEFFICIENTS",
                                                   "TURNSLIP_COEFFICIENTS",
                                                   "STRUCTURAL",
                                                   "CONTACT_PATCH",
                                                   "INFLATION_PRESSURE_RANGE",
                                                   "VERTICAL_FORCE_RANGE",
                                                   "LONG_SLIP_RANGE",
                                                   "SLIP_ANGLE_RANGE",
                                                   "INCLINATION_ANGLE_RANGE",
                                                   "TIRE_CONDITIONS",
                                                   "TYRE_CONDITIONS"};
  return sections;
}

std::string upper(std::string_view text) {
  std::string result{text};
  for (char& c : result) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return result;
}

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

struct Value {
  std::string text;  // the string (quotes removed) or the number as written
  bool quoted = false;
  bool empty = false;  // `KEY =` without a value: read as if the key were omitted (warned)
  int line = 0;
  int column = 0;  // 1-based, of the value's first character
};

struct Parsed {
  // section -> key -> value; the section's header line
  std::map<std::string, std::map<std::string, Value>> sections;
  std::map<std::string, int> section_lines;
};

// Keys without which the formula is undefined (a divisor or the peak); every other one defaults.
const std::set<std::string_view>& required_keys() {
  static const std::set<std::string_view> keys{
      "UNLOADED_RADIUS", "FNOMIN", "PCX1", "PDX1", "PKX1", "PCY1", "PDY1", "PKY1", "PKY2"};
  return keys;
}

class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(int line, int column, const std::string& message) const {
    std::ostringstream text;
    text << source_ << ':' << line;
    if (column > 0) text << ':' << column;
    text << ": error: " << message;
    throw TirFileError(text.str());
  }
  void warn(int line, const std::string& message) {
    warnings_.emplace_back(line, source_ + ':' + std::to_string(line) + ": warning: " + message);
    if (warnings_.size() >= 2 * max_listed_warnings) keep_first_warnings();
  }

  Parsed parse(std::string_view text) {
    Parsed parsed;
    // A UTF-8 byte-order mark (Windows editors write one) is no part of the first line.
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    if (text.starts_with("\xFF\xFE") || text.starts_with("\xFE\xFF")) {
      fail(1, 1, "the file is UTF-16 (a byte-order mark FF FE or FE FF): save it as ASCII or UTF-8");
    }
    std::string section;
    int line_number = 0;
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t end = std::min(text.find('\n', start), text.size());
      const std::string_view raw = text.substr(start, end - start);
      start = end + 1;
      ++line_number;
      const std::string_view line = trim(strip_comment(raw));
      if (line.empty()) {
        if (end == text.size()) break;
        continue;
      }
      if (line.front() == '[') {
        if (line.back() != ']') fail(line_number, column_of(raw, line), "expected ']' closing the section name");
        section = upper(trim(line.substr(1, line.size() - 2)));
        if (parsed.section_lines.contains(section))
          fail(line_number, column_of(raw, line), "section [" + section + "] given twice");
        parsed.section_lines[section] = line_number;
        parsed.sections[section];
        if (ignored_sections().contains(section)) {
          warn(line_number, "section [" + section + "] is not used by this tire model (not modelled); ignored");
        } else if (!accepted_unused_keys().contains(section)) {
          warn(line_number, "unknown section [" + section + "]; ignored");
        }
      } else if (ignored_sections().contains(section) ||
                 (!section.empty() && !accepted_unused_keys().contains(section))) {
        // contents of an ignored section: not parsed (e.g. the [SHAPE] table has no '=')
      } else {
        const std::size_t equals = line.find('=');
        if (equals == std::string_view::npos) fail(line_number, column_of(raw, line), "expected KEY = value");
        if (section.empty()) fail(line_number, column_of(raw, line), "a key before the first [SECTION]");
        const std::string key = upper(trim(line.substr(0, equals)));
        if (key.empty()) fail(line_number, column_of(raw, line), "missing key before '='");
        const std::string_view value_text = trim(line.substr(equals + 1));
        Value value;
        value.line = line_number;
        value.column =
            value_text.empty() ? column_of(raw, line) + static_cast<int>(equals) + 1 : column_of(raw, value_text);
        if (value_text.empty()) {
          // Fitting tools leave keys they have no value for empty (ROAD_INCREMENT =, WIDTH =): as if
          // omitted (a coefficient takes its default), an error only where the formula needs the number.
          if (!required_keys().contains(key) && key != "FITTYP" && accepted_unused_keys().contains(section)) {
            warn(line_number, key + " has no value after '='; read as if omitted");
            value.empty = true;
          } else {
            fail(line_number, value.column, key + ": missing value after '='");
          }
        } else if (value_text.front() == '\'' || value_text.front() == '"') {
          if (value_text.size() < 2 || value_text.back() != value_text.front())
            fail(line_number, value.column, key + ": unterminated string");
          value.text = std::string{value_text.substr(1, value_text.size() - 2)};
          value.quoted = true;
        } else {
          value.text = std::string{value_text};
        }
        auto& keys = parsed.sections[section];
        if (keys.contains(key)) {
          fail(line_number, column_of(raw, line),
               key + " given twice in [" + section + "] (first at line " + std::to_string(keys[key].line) + ")");
        }
        keys[key] = value;
      }
      if (end == text.size()) break;
    }
    return parsed;
  }

  double number(const Value& value, const std::string& key) const {
    if (value.quoted) fail(value.line, value.column, key + ": expected a number, not a string");
    double result = 0.0;
    const char* first = value.text.data();
    const char* last = first + value.text.size();
    if (*first == '+') ++first;
    const auto [end, error] = std::from_chars(first, last, result);
    if (error != std::errc{} || end != last) {
      const int offset = static_cast<int>(end - value.text.data());
      fail(value.line, value.column + (error != std::errc{} ? 0 : offset),
           key + ": '" + value.text + "' is not a number");
    }
    if (!std::isfinite(result)) fail(value.line, value.column, key + ": value must be finite");
    return result;
  }

  // In file order, the first max_listed_warnings (a file of a million unknown keys is 16 MiB of them).
  std::vector<std::string> take_warnings() {
    keep_first_warnings();
    std::vector<std::string> result;
    for (auto& warning : warnings_) result.push_back(std::move(warning.second));
    if (warnings_not_listed_ > 0) {
      result.push_back(source_ + ": warning: " + std::to_string(warnings_not_listed_) +
                       " more warnings after these (not listed)");
    }
    return result;
  }
  void keep_first_warnings() {
    std::stable_sort(warnings_.begin(), warnings_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    if (warnings_.size() > max_listed_warnings) {
      warnings_not_listed_ += warnings_.size() - max_listed_warnings;
      warnings_.resize(max_listed_warnings);
    }
  }
  const std::string& source() const { return source_; }

 private:
  // The line without its `$` or `!` comment (outside quotes).
  static std::string_view strip_comment(std::string_view line) {
    char quote = 0;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quote != 0) {
        if (c == quote) quote = 0;
      } else if (c == '\'' || c == '"') {
        quote = c;
      } else if (c == '$' || c == '!') {
        return line.substr(0, i);
      }
    }
    return line;
  }
  static int column_of(std::string_view raw, std::string_view part) {
    return static_cast<int>(part.data() - raw.data()) + 1;
  }

  std::string source_;
  static constexpr std::size_t max_listed_warnings = 100;
  std::vector<std::pair<int, std::string>> warnings_;
  std::size_t warnings_not_listed_ = 0;
};

// The [UNITS] the coefficients are written in: SI only (the coefficients of the formula are not
// converted; a file in mm or kN would give forces off by 1000).
void check_units(const Parser& parser, const Parsed& parsed) {
  const auto units = parsed.sections.find("UNITS");
  if (units == parsed.sections.end()) return;
  const std::map<std::string_view, std::set<std::string_view>> si{{"LENGTH", {"METER", "METRE", "M"}},
                                                                  {"FORCE", {"NEWTON", "N"}},
                                                                  {"ANGLE", {"RADIAN", "RADIANS", "RAD"}},
                                                                  {"MASS", {"KG", "KILOGRAM"}},
                                                                  {"TIME", {"SECOND", "SECONDS", "SEC", "S"}}};
  for (const auto& [key, value] : units->second) {
    const auto allowed = si.find(key);
    if (allowed == si.end()) continue;
    if (!allowed->second.contains(upper(value.text))) {
      parser.fail(value.line, value.column,
                  "[UNITS] " + key + " = '" + value.text +
                      "': only SI units are supported (the coefficients are not converted)");
    }
  }
}

}  // namespace

TirFile parse_tir(std::string_view text, const std::string& source_name) {
  Parser parser{source_name};
  const Parsed parsed = parser.parse(text);
  check_units(parser, parsed);

  TirFile result;
  MagicFormulaCoefficientSet& c = result.coefficients;
  const auto model = parsed.sections.find("MODEL");
  const Value* fittyp_value = nullptr;
  if (model != parsed.sections.end()) {
    const auto found = model->second.find("FITTYP");
    if (found != model->second.end()) fittyp_value = &found->second;
  }
  const Value* format_value = nullptr;
  if (model != parsed.sections.end()) {
    const auto found = model->second.find("PROPERTY_FILE_FORMAT");
    if (found != model->second.end() && !found->second.empty) format_value = &found->second;
  }
  if (fittyp_value != nullptr) {
    const double fittyp = parser.number((*fittyp_value), "FITTYP");
    if (fittyp == 61.0 || fittyp == 62.0) {
      c.version = MagicFormulaVersion::mf61;
    } else if (fittyp == 6.0 || fittyp == 21.0 || fittyp == 52.0) {
      c.version = MagicFormulaVersion::mf52;
    } else if (fittyp == 5.0) {
      // MF-Tyre 5.0/5.1 exports (Goodyear's truck files, which Chrono reads as PAC2002): the 5.2
      // equations with the coefficients they have.
      c.version = MagicFormulaVersion::mf52;
      parser.warn(fittyp_value->line, "FITTYP = 5 (MF-Tyre 5.0/5.1) is read as MF 5.2");
    } else {
      parser.fail(
          (*fittyp_value).line, (*fittyp_value).column,
          "FITTYP = " + (*fittyp_value).text + " is not supported: 61/62 (MF 6.1) or 5/6/21/52 (MF 5.x, PAC2002)");
    }
    c.fittyp = static_cast<int>(fittyp);
  } else if (format_value != nullptr && upper(format_value->text) == "PAC2002") {
    // ADAMS' PAC2002 files name the formula by their format instead: MF 5.2.
    c.version = MagicFormulaVersion::mf52;
    c.fittyp = 6;
  } else if (format_value != nullptr && upper(format_value->text) != "USER") {
    parser.fail(
        format_value->line, format_value->column,
        "PROPERTY_FILE_FORMAT = '" + format_value->text +
            "' without FITTYP is not supported: 'PAC2002' (MF 5.2), or FITTYP = 61/62 (MF 6.1), 5/6/21/52 (MF 5.x)");
  } else {
    parser.fail(
        model != parsed.sections.end() ? parsed.section_lines.at("MODEL") : 1, 0,
        "missing key 'FITTYP' in [MODEL] (61/62: MF 6.1, 5/6/21/52: MF 5.x; or PROPERTY_FILE_FORMAT = 'PAC2002')");
  }
  if (model != parsed.sections.end()) {
    const auto side = model->second.find("TYRESIDE");
    if (side != model->second.end() && !side->second.empty) {
      const std::string name = upper(side->second.text);
      if (name == "LEFT") {
        c.side = TireSide::left;
      } else if (name == "RIGHT") {
        c.side = TireSide::right;
      } else if (name == "UNKNOWN" || name == "SYMMETRIC") {
        // Exports that do not say which side was measured: MF-Tyre's default.
        c.side = TireSide::left;
        parser.warn(side->second.line, "TYRESIDE = '" + side->second.text +
                                           "' is read as 'LEFT' (MF-Tyre's default): the right wheels carry its "
                                           "mirror image");
      } else {
        parser.fail(side->second.line, side->second.column,
                    "TYRESIDE = '" + side->second.text + "': expected 'LEFT' or 'RIGHT' (or 'UNKNOWN', 'SYMMETRIC')");
      }
    }
    const auto ellipse = model->second.find("FE_METHOD");
    if (ellipse != model->second.end() && !ellipse->second.empty && upper(ellipse->second.text) != "NO") {
      parser.warn(ellipse->second.line, "FE_METHOD = '" + ellipse->second.text +
                                            "': the friction-ellipse combined slip is not modelled; the Magic "
                                            "Formula's combined-slip weights are used");
    }
  }

  std::map<std::pair<std::string_view, std::string_view>, const CoefficientField*> by_key;
  for (const CoefficientField& field : coefficient_fields()) by_key[{field.section, field.key}] = &field;
  for (const auto& [section, keys] : parsed.sections) {
    const auto accepted = accepted_unused_keys().find(section);
    if (accepted == accepted_unused_keys().end()) continue;  // ignored or unknown: warned at its header
    for (const auto& [key, value] : keys) {
      if (value.empty) continue;  // warned where read: as if omitted
      const auto field = by_key.find({section, key});
      if (field != by_key.end()) {
        c.*(field->second->member) = parser.number(value, key);
        if (c.version == MagicFormulaVersion::mf52 && key == "PKY4" && c.PKY4 != 2.0) {
          parser.warn(value.line, "PKY4 = " + value.text + ": the MF 5.2 formula (FITTYP " + std::to_string(c.fittyp) +
                                      ") fixes it at 2; this value is not used");
        }
        if (c.version == MagicFormulaVersion::mf52 && mf61_only_keys().contains(key) &&
            c.*(field->second->member) != 0.0) {
          parser.warn(value.line, key + " = " + value.text + " is an MF 6.1 coefficient: the MF 5.2 formula (FITTYP " +
                                      std::to_string(c.fittyp) + ") does not use it");
        }
        if (c.version == MagicFormulaVersion::mf61 && key == "QBZ4" && c.QBZ4 != 0.0) {
          parser.warn(value.line,
                      "QBZ4 = " + value.text +
                          " is not in MF 6.1's trail (eq. 4.E40 has QBZ5 and QBZ6; QBZ4 is MF 5.2's, and "
                          "TNO's MF-Tyre uses it in 6.1 too): the aligning moment with camber leaves it out");
        }
      } else if (neutral_scaling_keys().contains(key) && section == "SCALING_COEFFICIENTS") {
        if (parser.number(value, key) != 1.0) {
          parser.warn(value.line,
                      key + " = " + value.text + " scales an effect this tire model does not compute; ignored");
        }
      } else if (!accepted->second.contains(key)) {
        parser.warn(value.line, "unknown key '" + key + "' in [" + section + "]; ignored");
      }
    }
  }
  for (const CoefficientField& field : coefficient_fields()) {
    if (!required_keys().contains(field.key)) continue;
    const auto section = parsed.sections.find(std::string{field.section});
    if (section != parsed.sections.end() && section->second.contains(std::string{field.key})) continue;
    parser.fail(section != parsed.sections.end() ? parsed.section_lines.at(std::string{field.section}) : 1, 0,
                "missing key '" + std::string{field.key} + "' in [" + std::string{field.section} + "]");
  }
  if (c.version == MagicFormulaVersion::mf61) {
    const auto& lateral = parsed.sections.at("LATERAL_COEFFICIENTS");
    if (const auto pky4 = lateral.find("PKY4"); pky4 != lateral.end() && pky4->second.empty) {
      parser.fail(pky4->second.line, pky4->second.column, "PKY4: missing value after '=' (MF 6.1 needs it)");
    }
  }
  if (c.version == MagicFormulaVersion::mf61 && !parsed.sections.at("LATERAL_COEFFICIENTS").contains("PKY4")) {
    parser.fail(parsed.section_lines.at("LATERAL_COEFFICIENTS"), 0,
                "missing key 'PKY4' in [LATERAL_COEFFICIENTS] (MF 6.1 needs it; MF 5.2 fixes it at 2)");
  }
  // Physical checks at the key that is wrong.
  auto where = [&](std::string_view section, std::string_view key) -> const Value& {
    return parsed.sections.at(std::string{section}).at(std::string{key});
  };
  if (c.PDY1 < 0.0) {
    // Some fits come out with the lateral friction's sign flipped (PDY1 < 0 and so mu_y < 0; Goodyear's
    // MF-Tyre 5.0 exports): D_y and B_y = K_y / (C_y D_y) then both change sign and F_y = D_y sin(C_y
    // atan(B_y alpha ...)) is the same. So is the slip-ratio-induced side force when RVY1-3 change sign
    // with mu_y. Read as the same tire with a positive friction.
    parser.warn(where("LATERAL_COEFFICIENTS", "PDY1").line,
                "PDY1 = " + where("LATERAL_COEFFICIENTS", "PDY1").text +
                    " < 0: the lateral friction's sign is flipped in this fit (the same F_y with PDY1, PDY2 and "
                    "RVY1-3 negated); read so");
    c.PDY1 = -c.PDY1, c.PDY2 = -c.PDY2;
    c.RVY1 = -c.RVY1, c.RVY2 = -c.RVY2, c.RVY3 = -c.RVY3;
  }
  auto positive = [&](std::string_view section, std::string_view key, double value, const std::string& why) {
    if (!(value > 0.0))
      parser.fail(where(section, key).line, where(section, key).column,
                  std::string{key} + " must be > 0 (" + why + ")");
  };
  positive("VERTICAL", "FNOMIN", c.FNOMIN, "the nominal load, N");
  positive("DIMENSION", "UNLOADED_RADIUS", c.UNLOADED_RADIUS, "m");
  positive("LONGITUDINAL_COEFFICIENTS", "PCX1", c.PCX1, "the shape factor");
  positive("LONGITUDINAL_COEFFICIENTS", "PDX1", c.PDX1, "the friction at the nominal load");
  positive("LONGITUDINAL_COEFFICIENTS", "PKX1", c.PKX1, "the slip stiffness per load at the nominal load");
  positive("LATERAL_COEFFICIENTS", "PCY1", c.PCY1, "the shape factor");
  positive("LATERAL_COEFFICIENTS", "PDY1", c.PDY1, "the friction at the nominal load");
  if (!(c.PKY1 < 0.0)) {
    parser.fail(where("LATERAL_COEFFICIENTS", "PKY1").line, where("LATERAL_COEFFICIENTS", "PKY1").column,
                "PKY1 must be < 0: the ISO sign convention of .tir files (a positive slip angle gives a negative "
                "lateral force); this value would push the tire towards its slip");
  }
  if (c.PKY2 == 0.0) {
    parser.fail(where("LATERAL_COEFFICIENTS", "PKY2").line, where("LATERAL_COEFFICIENTS", "PKY2").column,
                "PKY2 must not be 0 (the load at which the cornering stiffness peaks, in FNOMIN)");
  }
  result.warnings = parser.take_warnings();
  return result;
}

TirFile read_tir_file(const std::filesystem::path& file) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(file, error);
  if (error || !std::filesystem::is_regular_file(status)) {
    throw TirFileError(file.string() + ": error: not a regular file (a .tir file is read only from one)");
  }
  const std::uintmax_t size = std::filesystem::file_size(file, error);
  if (error) throw TirFileError(file.string() + ": error: cannot read the .tir file's size: " + error.message());
  if (size > max_tir_file_bytes) {
    throw TirFileError(file.string() + ": error: the .tir file is " + std::to_string(size) +
                       " bytes, more than the limit of " + std::to_string(max_tir_file_bytes) + " bytes");
  }
  std::ifstream in{file, std::ios::binary};
  if (!in) throw TirFileError(file.string() + ": error: cannot open the .tir file");
  // Read at most one byte past the limit: a file that grew after the size check is still bounded.
  std::string bytes(static_cast<std::size_t>(max_tir_file_bytes) + 1, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (bytes.size() > max_tir_file_bytes) {
    throw TirFileError(file.string() + ": error: the .tir file grew past the limit of " +
                       std::to_string(max_tir_file_bytes) + " bytes while it was read");
  }
  TirFile parsed = parse_tir(bytes, file.string());
  parsed.text = std::move(bytes);
  return parsed;
}

std::string write_tir(const MagicFormulaCoefficientSet& c) {
  std::ostringstream out;
  out.precision(17);
  out << "[MDI_HEADER]\nFILE_TYPE = 'tir'\nFILE_VERSION = 3.0\nFILE_FORMAT = 'ASCII'\n"
      << "$ written by hilemu (emulator/tires/tir_file.cpp)\n"
      << "[UNITS]\nLENGTH = 'meter'\nFORCE = 'newton'\nANGLE = 'radians'\nMASS = 'kg'\nTIME = 'second'\n"
      << "[MODEL]\nFITTYP = " << c.fittyp << "\nTYRESIDE = '" << (c.side == TireSide::left ? "LEFT" : "RIGHT") << "'\n";
  std::string_view section;
  for (const CoefficientField& field : coefficient_fields()) {
    if (field.section != section) {
      section = field.section;
      out << '[' << section << "]\n";
    }
    out << field.key << " = " << c.*(field.member) << '\n';
  }
  return out.str();
}

}  // namespace hilemu::emulator
