// The real-world corpus in ../shared/dbc: every file loads without error, and each quirk its README
// lists is reported as a warning at the line that contains it. The expected lines are found in the
// files themselves (by the pattern of the quirk), so the test checks positions, not just counts.

#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "dbc/parser.hpp"
#include "tests/dbc/corpus.hpp"

namespace hilemu::dbc {
namespace {

std::vector<std::filesystem::path> corpus_files() {
  std::vector<std::filesystem::path> files;
  for (const char* folder : {"opendbc", "opendbc_generated"}) {
    for (const auto& entry : std::filesystem::directory_iterator(test::shared_directory() / "dbc" / folder)) {
      if (entry.path().extension() == ".dbc") files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::filesystem::path corpus_file(const std::string& relative) { return test::shared_directory() / "dbc" / relative; }

using LinePattern = std::function<bool(std::string_view)>;

// 1-based numbers of the lines matching `pattern`.
std::vector<std::uint32_t> lines_matching(const std::filesystem::path& path, const LinePattern& pattern) {
  std::ifstream stream(path, std::ios::binary);
  std::vector<std::uint32_t> lines;
  std::string line;
  for (std::uint32_t number = 1; std::getline(stream, line); ++number) {
    if (pattern(line)) lines.push_back(number);
  }
  return lines;
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// The decimal number at the start of `text` (0 if none), and the rest.
std::pair<unsigned long long, std::string_view> leading_number(std::string_view text) {
  unsigned long long value = 0;
  std::size_t i = 0;
  while (i < text.size() && is_digit(text[i]) && value < (1ULL << 40))
    value = value * 10 + static_cast<unsigned>(text[i++] - '0');
  return {i == 0 ? 0 : value, text.substr(i)};
}

// `BO_ <id> ` with the id written in the file within [low, high].
LinePattern message_with_id(unsigned long long low, unsigned long long high) {
  return [=](std::string_view line) {
    if (line.substr(0, 4) != "BO_ ") return false;
    const auto [id, rest] = leading_number(line.substr(4));
    return id >= low && id <= high && !rest.empty() && rest.front() == ' ';
  };
}

// A message or signal definition whose name starts with a digit.
bool defines_name_with_digit(std::string_view line) {
  if (line.substr(0, 4) == "BO_ ") {
    const auto [id, rest] = leading_number(line.substr(4));
    return rest.size() > 1 && rest[0] == ' ' && is_digit(rest[1]);
  }
  const std::size_t start = line.find_first_not_of(" \t");
  return start != std::string_view::npos && line.substr(start, 4) == "SG_ " && line.size() > start + 4 &&
         is_digit(line[start + 4]);
}

bool has_number_without_leading_digit(std::string_view line) {
  for (std::size_t i = 1; i + 1 < line.size(); ++i) {
    if (line[i] == '.' && is_digit(line[i + 1]) &&
        std::string_view("(|,[-").find(line[i - 1]) != std::string_view::npos) {
      return true;
    }
  }
  return false;
}

// `<prefix><digits> "`
LinePattern number_then_string(std::string prefix) {
  return [prefix = std::move(prefix)](std::string_view line) {
    if (line.substr(0, prefix.size()) != prefix) return false;
    const auto [id, rest] = leading_number(line.substr(prefix.size()));
    return rest.substr(0, 2) == " \"" && rest.size() < line.size() - prefix.size();
  };
}

std::string line_text(const std::filesystem::path& path, std::uint32_t wanted) {
  std::ifstream stream(path, std::ios::binary);
  std::string line;
  for (std::uint32_t number = 1; std::getline(stream, line); ++number) {
    if (number == wanted) return line;
  }
  return {};
}

bool warned_at(const LoadResult& result, DiagnosticCode code, std::uint32_t line) {
  return std::any_of(result.diagnostics.begin(), result.diagnostics.end(), [&](const Diagnostic& diagnostic) {
    return diagnostic.severity == Severity::warning && diagnostic.code == code && diagnostic.location.line == line;
  });
}

std::size_t warnings_with(const LoadResult& result, DiagnosticCode code) {
  return static_cast<std::size_t>(std::count_if(result.diagnostics.begin(), result.diagnostics.end(),
                                                [&](const Diagnostic& d) { return d.code == code; }));
}

class Corpus : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!test::shared_corpus_present()) GTEST_SKIP() << test::missing_corpus_message();
  }
  // Loads a corpus file, which must load (no errors).
  static LoadResult load(const std::string& relative) {
    LoadResult result = load_file(corpus_file(relative));
    EXPECT_TRUE(result.ok()) << relative;
    return result;
  }
  // Every line matching `pattern` carries a warning `code`, and there is at least one such line.
  static void expect_warning_on_lines(const std::string& relative, const LinePattern& pattern, DiagnosticCode code) {
    const LoadResult result = load(relative);
    const auto lines = lines_matching(corpus_file(relative), pattern);
    EXPECT_FALSE(lines.empty()) << relative << ": the quirk is no longer in the file";
    for (const std::uint32_t line : lines) {
      EXPECT_TRUE(warned_at(result, code, line))
          << relative << ":" << line << ": " << line_text(corpus_file(relative), line);
    }
  }
};

TEST_F(Corpus, EveryFileLoadsWithoutErrors) {
  const auto files = corpus_files();
  EXPECT_EQ(files.size(), 97U);
  std::size_t loaded = 0, warnings = 0, messages = 0, signals = 0;
  for (const auto& path : files) {
    const LoadResult result = load_file(path);
    for (const Diagnostic& diagnostic : result.diagnostics) {
      if (diagnostic.severity == Severity::error) ADD_FAILURE() << to_string(diagnostic);
      // Every warning points into the file.
      EXPECT_GT(diagnostic.location.line, 0U) << to_string(diagnostic);
    }
    if (!result.ok()) continue;
    ++loaded;
    warnings += result.warning_count();
    messages += result.database->messages().size();
    for (const Message& message : result.database->messages()) signals += message.signals().size();
  }
  EXPECT_EQ(loaded, files.size());
  std::cout << "[ corpus   ] " << loaded << "/" << files.size() << " files loaded, " << messages << " messages, "
            << signals << " signals, " << warnings << " warnings\n";
  RecordProperty("loaded", static_cast<int>(loaded));
  RecordProperty("warnings", static_cast<int>(warnings));
}

TEST_F(Corpus, StandardIdsAbove0x7FFWithoutBit31AreWarningsAndBecome29BitIds) {
  // BO_ ids 2048 .. 2^29-1 written without bit 31.
  const LinePattern pattern = message_with_id(2048, 0x1FFFFFFF);
  for (const std::string file :
       {"opendbc/chrysler_cusw.dbc", "opendbc/fca_giorgio.dbc", "opendbc/gm_global_a_lowspeed.dbc",
        "opendbc/vw_mqbevo.dbc", "opendbc_generated/vw_meb_generated.dbc",
        "opendbc_generated/honda_crv_ex_2017_body_generated.dbc"}) {
    const LoadResult result = load(file);
    for (const std::uint32_t line : lines_matching(corpus_file(file), pattern)) {
      EXPECT_TRUE(warned_at(result, DiagnosticCode::standard_id_above_11_bits, line)) << file << ":" << line;
    }
    EXPECT_GT(warnings_with(result, DiagnosticCode::standard_id_above_11_bits), 0U) << file;
  }
  const LoadResult chrysler = load("opendbc/chrysler_cusw.dbc");
  const Message* left = chrysler.database->find_message("BSM_LEFT");
  ASSERT_NE(left, nullptr);
  EXPECT_TRUE(left->is_extended());
  EXPECT_EQ(chrysler.database->find_message(0x62CC033, true), left);
}

TEST_F(Corpus, IdWithBit30SetIsAWarning) {
  expect_warning_on_lines("opendbc/toyota_2017_ref_pt.dbc", message_with_id(0x20000000, 0x7FFFFFFF),
                          DiagnosticCode::id_above_29_bits);
}

TEST_F(Corpus, NamesStartingWithADigitAreWarnings) {
  for (const char* file :
       {"opendbc/mazda_2017.dbc", "opendbc/psa_aee2010_r3.dbc", "opendbc/opendbc_can_tests_test.dbc"}) {
    expect_warning_on_lines(file, defines_name_with_digit, DiagnosticCode::name_starts_with_digit);
  }
}

TEST_F(Corpus, MissingSemicolonsAfterCommentsAndValueTablesAreWarnings) {
  struct Known {
    const char* file;
    std::uint32_t line;
    const char* statement;
  };
  for (const Known& known :
       {Known{"opendbc/toyota_radar_dsu_tssp.dbc", 138, "CM_ \"Front target\""},
        Known{"opendbc_generated/chrysler_pacifica_2017_hybrid_generated.dbc", 182, "VAL_ 320 ACC_OFF_REQ"}}) {
    const std::string text = line_text(corpus_file(known.file), known.line);
    ASSERT_EQ(text.rfind(known.statement, 0), 0U) << known.file << ":" << known.line << " is now: " << text;
    ASSERT_EQ(text.find(';'), std::string::npos) << known.file << ":" << known.line << " has its ';' now";
    const LoadResult result = load(known.file);
    EXPECT_TRUE(warned_at(result, DiagnosticCode::missing_semicolon, known.line)) << known.file << ":" << known.line;
  }
}

TEST_F(Corpus, NumbersWithoutLeadingDigitAreWarnings) {
  expect_warning_on_lines("opendbc_generated/chrysler_pacifica_2017_hybrid_generated.dbc",
                          has_number_without_leading_digit, DiagnosticCode::number_without_leading_digit);
}

TEST_F(Corpus, SignalCommentsWithoutSignalNameAreWarnings) {
  const LinePattern pattern = number_then_string("CM_ SG_ ");
  expect_warning_on_lines("opendbc_generated/acura_ilx_2016_can_generated.dbc", pattern,
                          DiagnosticCode::comment_without_signal_name);
  expect_warning_on_lines("opendbc_generated/honda_civic_hatchback_ex_2017_can_generated.dbc", pattern,
                          DiagnosticCode::comment_without_signal_name);
}

TEST_F(Corpus, CommentsWithoutObjectKeywordAreWarnings) {
  expect_warning_on_lines("opendbc_generated/hyundai_can_generated.dbc", number_then_string("CM_ "),
                          DiagnosticCode::comment_without_object_type);
}

TEST_F(Corpus, OverlappingSignalsAreWarningsOnSignalLines) {
  for (const std::string file : {"opendbc/vw_mqb.dbc", "opendbc/vw_pq.dbc", "opendbc/volvo_v40_2017_pt.dbc",
                                 "opendbc/hyundai_i30_2014.dbc", "opendbc_generated/toyota_nodsu_pt_generated.dbc"}) {
    const LoadResult result = load(file);
    std::size_t found = 0;
    for (const Diagnostic& diagnostic : result.diagnostics) {
      if (diagnostic.code != DiagnosticCode::overlapping_signals) continue;
      ++found;
      EXPECT_EQ(diagnostic.severity, Severity::warning);
      EXPECT_NE(line_text(corpus_file(file), diagnostic.location.line).find("SG_ "), std::string::npos)
          << to_string(diagnostic);
    }
    EXPECT_GT(found, 0U) << file;
  }
}

TEST_F(Corpus, SignalsThatDoNotFitTheirMessageAreWarningsOnSignalLines) {
  for (const std::string file : {"opendbc/FORD_CADS_64.dbc", "opendbc/mazda_3_2019.dbc"}) {
    const LoadResult result = load(file);
    std::size_t found = 0;
    for (const Diagnostic& diagnostic : result.diagnostics) {
      if (diagnostic.code != DiagnosticCode::signal_outside_payload) continue;
      ++found;
      EXPECT_NE(line_text(corpus_file(file), diagnostic.location.line).find("SG_ "), std::string::npos)
          << to_string(diagnostic);
    }
    EXPECT_GT(found, 0U) << file;
  }
}

TEST_F(Corpus, WhitespaceAndEncodingVariantsLoadSilently) {
  // CRLF line ends (ESR, mazda_rx8), UTF-8 strings (vw_pq, psa, hyundai_canfd): no syntax warnings.
  for (const std::string file :
       {"opendbc/ESR.dbc", "opendbc/mazda_rx8.dbc", "opendbc_generated/hyundai_canfd_generated.dbc"}) {
    const LoadResult result = load(file);
    EXPECT_EQ(warnings_with(result, DiagnosticCode::syntax), 0U) << file;
  }
}

TEST_F(Corpus, MultiplexerWithoutValueStillMultiplexesThroughSgMulVal) {
  // vw_pq's Motor_2 marks MO2_Mp_Code with a bare `m`; SG_MUL_VAL_ makes it the multiplexer.
  const LoadResult result = load("opendbc/vw_pq.dbc");
  const Message* motor = result.database->find_message("Motor_2");
  ASSERT_NE(motor, nullptr);
  const Signal* gear_code = motor->find_signal("MO2_Getr_Code");
  ASSERT_NE(gear_code, nullptr);
  EXPECT_EQ(motor->signals()[*gear_code->multiplexer_index()].name(), "MO2_Mp_Code");
  Frame frame = motor->empty_frame();
  frame.data[0] = 2U << 6 | 0x15;  // MO2_Mp_Code = 2 selects MO2_Getr_Code = 0x15
  std::vector<double> values(motor->signals().size());
  std::vector<SignalState> states(motor->signals().size());
  motor->decode(frame, values, states);
  const auto index = *motor->signal_index("MO2_Getr_Code");
  EXPECT_EQ(states[index], SignalState::valid);
  EXPECT_EQ(values[index], 0x15);
}

}  // namespace
}  // namespace hilemu::dbc
