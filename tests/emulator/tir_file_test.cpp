// The .tir reader: the shipped file reads, writes and reads back to the same coefficients; every
// problem is located (file:line for warnings, file:line:column for errors).

#include "emulator/tires/tir_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace hilemu::emulator {
namespace {

const std::string shipped = std::string{HILEMU_SOURCE_DIR} + "/emulator/tires/data/volvo_s90_245_45r18.tir";

// The smallest file the reader accepts: the required keys only.
std::string minimal(const std::string& model = "FITTYP = 61", const std::string& lateral_extra = "") {
  return "[MDI_HEADER]\nFILE_TYPE = 'tir'\n"  // 1-2
         "[MODEL]\n" +
         model +
         "\n"                                                                                       // 3-4
         "[DIMENSION]\nUNLOADED_RADIUS = 0.35\n"                                                    // 5-6
         "[VERTICAL]\nFNOMIN = 5000 $ N\n"                                                          // 7-8
         "[LONGITUDINAL_COEFFICIENTS]\nPCX1 = 1.6\nPDX1 = 1.0\nPKX1 = 20\n"                         // 9-12
         "[LATERAL_COEFFICIENTS]\nPCY1 = 1.3\nPDY1 = 0.95\nPKY1 = -19.9\nPKY2 = 1.5\nPKY4 = 2\n" +  // 13-18
         lateral_extra;
}

TEST(TirFile, TheShippedFileRoundTripsThroughTheWriterUnchanged) {
  const TirFile read = read_tir_file(shipped);
  EXPECT_TRUE(read.warnings.empty()) << read.warnings.front();
  EXPECT_EQ(read.coefficients.version, MagicFormulaVersion::mf61);
  EXPECT_EQ(read.coefficients.PKY1, -19.9);
  EXPECT_EQ(read.coefficients.FNOMIN, 5000.0);
  EXPECT_EQ(read.coefficients.LMUY, 1.0);
  const std::string text = write_tir(read.coefficients);
  const TirFile again = parse_tir(text, "written.tir");
  EXPECT_TRUE(again.warnings.empty());
  EXPECT_EQ(again.coefficients, read.coefficients) << "every coefficient bit for bit";
  EXPECT_EQ(write_tir(again.coefficients), text);
}

TEST(TirFile, TheWriterKeepsEveryDigitOfAnAwkwardNumber) {
  TirFile file = parse_tir(minimal(), "m.tir");
  file.coefficients.PEY1 = 0.1 + 0.2;  // 0.30000000000000004
  file.coefficients.RBX2 = -1.0e-300;
  EXPECT_EQ(parse_tir(write_tir(file.coefficients), "w.tir").coefficients, file.coefficients);
}

TEST(TirFile, CommentsQuotesAndCaseAreTheFormatsAndOmittedCoefficientsDefault) {
  const TirFile file = parse_tir(
      "$ header comment\n[MDI_HEADER]\nFILE_TYPE = 'tir' ! bang comment\n[model]\nfittyp = 61\n"
      "[DIMENSION]\nUNLOADED_RADIUS=0.35$no space\n[VERTICAL]\nFNOMIN = +5.0e3\n"
      "[LONGITUDINAL_COEFFICIENTS]\nPCX1 = 1.6\nPDX1 = 1.0\nPKX1 = 20\n"
      "[LATERAL_COEFFICIENTS]\nPCY1 = 1.3\nPDY1 = 0.95\nPKY1 = -19.9\nPKY2 = 1.5\nPKY4 = 2\n",
      "c.tir");
  EXPECT_EQ(file.coefficients.FNOMIN, 5000.0);
  EXPECT_EQ(file.coefficients.UNLOADED_RADIUS, 0.35);
  EXPECT_EQ(file.coefficients.PEX1, 0.0) << "coefficients not given are 0";
  EXPECT_EQ(file.coefficients.LKX, 1.0) << "scaling factors not given are 1";
}

TEST(TirFile, UnknownKeysAndSectionsAreWarnedWithFileAndLine) {
  const TirFile file = parse_tir(
      minimal("FITTYP = 61", "PKY99 = 3\n[OVERTURNING_COEFFICIENTS]\nQSX1 = 0\n[WHATEVER]\nX = 1\n"), "w.tir");
  ASSERT_EQ(file.warnings.size(), 3u);
  EXPECT_EQ(file.warnings[0], "w.tir:19: warning: unknown key 'PKY99' in [LATERAL_COEFFICIENTS]; ignored");
  EXPECT_EQ(file.warnings[1].rfind("w.tir:20: warning: section [OVERTURNING_COEFFICIENTS] is not used", 0), 0u)
      << file.warnings[1];
  EXPECT_EQ(file.warnings[2], "w.tir:22: warning: unknown section [WHATEVER]; ignored");
}

void expect_error(const std::string& text, const std::string& located);

// Files as fitting tools and other simulators ship them (Chrono's data, ADAMS' PAC2002, Goodyear's
// MF-Tyre 5.0 exports, Windows editors): what they carry that this model does not compute loads with a
// located warning where it could matter and none where it cannot.
TEST(TirFile, FilesAsOtherToolsWriteThemLoadWithWarningsWhereTheyMatter) {
  const TirFile bom = parse_tir("\xEF\xBB\xBF" + minimal(), "bom.tir");
  EXPECT_TRUE(bom.warnings.empty()) << bom.warnings.front();
  EXPECT_EQ(bom.coefficients.PKY1, -19.9);

  EXPECT_EQ(parse_tir(minimal("FITTYP = 52"), "f.tir").coefficients.version, MagicFormulaVersion::mf52);
  const TirFile five = parse_tir(minimal("FITTYP = 5"), "f.tir");
  EXPECT_EQ(five.coefficients.version, MagicFormulaVersion::mf52);
  ASSERT_EQ(five.warnings.size(), 1U);
  EXPECT_EQ(five.warnings[0], "f.tir:4: warning: FITTYP = 5 (MF-Tyre 5.0/5.1) is read as MF 5.2");

  const TirFile unknown_side = parse_tir(minimal("FITTYP = 61\nTYRESIDE = 'UNKNOWN'"), "s.tir");
  EXPECT_EQ(unknown_side.coefficients.side, TireSide::left);
  ASSERT_EQ(unknown_side.warnings.size(), 1U);
  EXPECT_EQ(unknown_side.warnings[0].rfind("s.tir:5: warning: TYRESIDE = 'UNKNOWN' is read as 'LEFT'", 0), 0U);

  // MF-Tyre's solver switches, vertical-model and relaxation keys: known, not warned. Friction-ellipse
  // combined slip changes the forces: warned. An empty value where nothing is read: warned, not refused.
  const TirFile adams = parse_tir(
      minimal("FITTYP = 61\nCONTACT_MODEL = 'DEFAULT'\nBELT_DYNAMICS = 'NO'\nFE_METHOD = 'YES'\nROAD_INCREMENT =",
              "PTY3 = 0\n[SCALING_COEFFICIENTS]\nLKG = 1\nLIP = 1.1\n"),
      "a.tir");
  ASSERT_EQ(adams.warnings.size(), 3U) << adams.warnings.front();
  EXPECT_EQ(adams.warnings[0].rfind("a.tir:7: warning: FE_METHOD = 'YES': the friction-ellipse", 0), 0U)
      << adams.warnings[0];
  EXPECT_EQ(adams.warnings[1], "a.tir:8: warning: ROAD_INCREMENT has no value after '='; read as if omitted");
  EXPECT_EQ(adams.warnings[2].rfind("a.tir:26: warning: LIP = 1.1 scales an effect", 0), 0U) << adams.warnings[2];

  // A 5.2 file with a 6.1 coefficient was written for the other formula.
  const TirFile mixed = parse_tir(minimal("FITTYP = 6", "PPY3 = -0.6\nPPY4 = 0\n"), "m.tir");
  ASSERT_EQ(mixed.warnings.size(), 1U);
  EXPECT_EQ(mixed.warnings[0],
            "m.tir:19: warning: PPY3 = -0.6 is an MF 6.1 coefficient: the MF 5.2 formula (FITTYP "
            "6) does not use it");
  // So is one of 6.1's aligning-moment camber terms (5.2 has QBZ4 and a signed QDZ3 instead).
  const TirFile aligning = parse_tir(minimal("FITTYP = 6", "[ALIGNING_COEFFICIENTS]\nQDZ10 = 0.3\n"), "z.tir");
  ASSERT_EQ(aligning.warnings.size(), 1U);
  EXPECT_NE(aligning.warnings[0].find("z.tir:20: warning: QDZ10 = 0.3 is an MF 6.1 coefficient"), std::string::npos)
      << aligning.warnings[0];
}

// A file of a million unknown keys (16 MiB) would print a million warnings: the first 100 in file order
// are listed and the rest counted in one line.
TEST(TirFile, WarningsAreListedUpToAHundredInFileOrderAndTheRestCounted) {
  std::string extra;
  for (int index = 0; index < 250; ++index) extra += "NO_SUCH_KEY_" + std::to_string(index) + " = 1\n";
  const TirFile file = parse_tir(minimal("FITTYP = 61", extra), "w.tir");
  ASSERT_EQ(file.warnings.size(), 101U);
  EXPECT_NE(file.warnings.front().find("w.tir:19: warning: unknown key 'NO_SUCH_KEY_0'"), std::string::npos)
      << file.warnings.front();
  EXPECT_NE(file.warnings[99].find("'NO_SUCH_KEY_99'"), std::string::npos) << file.warnings[99];
  EXPECT_EQ(file.warnings.back(), "w.tir: warning: 150 more warnings after these (not listed)");
}

TEST(TirFile, AnEmptyValueIsAnOmittedKeyUnlessTheFormulaNeedsItAndUtf16IsRefused) {
  expect_error(minimal().replace(minimal().find("PKY4 = 2"), 8, "PKY4 ="),
               "e.tir:18:7: error: PKY4: missing value after '='");
  expect_error(minimal("FITTYP = 61").replace(minimal().find("PKY2 = 1.5"), 10, "PKY2 ="),
               "e.tir:17:7: error: PKY2: missing value after '='");
  const TirFile omitted = parse_tir(minimal("FITTYP = 61", "PEY1 =\n"), "o.tir");
  EXPECT_EQ(omitted.coefficients.PEY1, 0.0);
  ASSERT_EQ(omitted.warnings.size(), 1U);
  EXPECT_EQ(omitted.warnings[0], "o.tir:19: warning: PEY1 has no value after '='; read as if omitted");
  // MF 5.2 fixes PKY4 at 2: empty, it is as omitted; given otherwise, it is said not to act.
  const auto with_pky4 = [](std::string text, const std::string& pky4) {
    return text.replace(text.find("PKY4 = 2"), 8, pky4);
  };
  const TirFile mf52 = parse_tir(with_pky4(minimal("FITTYP = 6\nTYRESIDE ="), "PKY4 ="), "f.tir");
  EXPECT_EQ(mf52.coefficients.side, TireSide::left) << "TYRESIDE without a value: the default side";
  ASSERT_EQ(mf52.warnings.size(), 2U);
  EXPECT_EQ(mf52.warnings[1], "f.tir:19: warning: PKY4 has no value after '='; read as if omitted");
  const TirFile pky4 = parse_tir(with_pky4(minimal("FITTYP = 6"), "PKY4 = 1.8"), "p.tir");
  ASSERT_EQ(pky4.warnings.size(), 1U);
  EXPECT_EQ(pky4.warnings[0],
            "p.tir:18: warning: PKY4 = 1.8: the MF 5.2 formula (FITTYP 6) fixes it at 2; this value "
            "is not used");
  expect_error(minimal("FITTYP ="), "e.tir:4:9: error: FITTYP: missing value after '='");
  expect_error(std::string("\xFF\xFE[\0M\0", 6), "e.tir:1:1: error: the file is UTF-16");
}

void expect_error(const std::string& text, const std::string& located) {
  try {
    parse_tir(text, "e.tir");
    FAIL() << "accepted; expected " << located;
  } catch (const TirFileError& error) {
    EXPECT_NE(std::string{error.what()}.find(located), std::string::npos) << error.what();
    EXPECT_EQ(error.exit_status(), 2);
  }
}

TEST(TirFile, BadNumbersAndMissingKeysAreLocatedErrors) {
  std::string text = minimal();
  text.replace(text.find("PKX1 = 20"), 9, "PKX1 = 2O");
  expect_error(text, "e.tir:12:9: error: PKX1: '2O' is not a number");
  text = minimal();
  text.replace(text.find("PCY1 = 1.3"), 10, "PCY1 = 'a'");
  expect_error(text, "e.tir:14:8: error: PCY1: expected a number, not a string");
  text = minimal();
  text.replace(text.find("FNOMIN = 5000 $ N\n"), 18, "");
  expect_error(text, "e.tir:7: error: missing key 'FNOMIN' in [VERTICAL]");
  text = minimal();
  text.replace(text.find("PKY4 = 2\n"), 9, "");
  expect_error(text, "e.tir:13: error: missing key 'PKY4'");
  expect_error(minimal("FITTYP = 7"), "e.tir:4:10: error: FITTYP = 7 is not supported");
  expect_error(minimal("FITTYP = 61", "PKY1 = 2\n"), "e.tir:19:1: error: PKY1 given twice");
  expect_error(minimal("FITTYP = 61\n[UNITS]\nLENGTH = 'mm'"), "e.tir:6:10: error: [UNITS] LENGTH = 'mm'");
  text = minimal();
  text.replace(text.find("PKY1 = -19.9"), 12, "PKY1 = +19.9");
  expect_error(text, "e.tir:16:8: error: PKY1 must be < 0");
  expect_error(minimal("FITTYP = 61\nnot a key"), "e.tir:5:1: error: expected KEY = value");
}

TEST(TirFile, Fittyp6And21AreMagicFormula52WithoutPky4) {
  for (const char* model : {"FITTYP = 6", "FITTYP = 21"}) {
    std::string text = minimal(model);
    text.replace(text.find("PKY4 = 2\n"), 9, "");
    EXPECT_EQ(parse_tir(text, "f.tir").coefficients.version, MagicFormulaVersion::mf52) << model;
  }
  EXPECT_EQ(parse_tir(minimal("FITTYP = 62"), "f.tir").coefficients.version, MagicFormulaVersion::mf61);
}

// ADAMS' PAC2002 files carry no FITTYP: their PROPERTY_FILE_FORMAT names the formula (MF 5.2). Another
// format without FITTYP is refused where it is named, not read as the wrong formula.
TEST(TirFile, Pac2002WithoutFittypIsMagicFormula52AndAnotherFormatIsRefused) {
  std::string text = minimal("PROPERTY_FILE_FORMAT = 'PAC2002'\nUSE_MODE = 14");
  text.replace(text.find("PKY4 = 2\n"), 9, "");
  const TirFile file = parse_tir(text, "p.tir");
  EXPECT_EQ(file.coefficients.version, MagicFormulaVersion::mf52);
  EXPECT_EQ(parse_tir(write_tir(file.coefficients), "w.tir").coefficients, file.coefficients);
  expect_error(minimal("PROPERTY_FILE_FORMAT = 'PAC94'"),
               "e.tir:4:24: error: PROPERTY_FILE_FORMAT = 'PAC94' without FITTYP");
}

// TYRESIDE says which side of the car the coefficients describe (the other side is mounted mirrored):
// read, written back, MF-Tyre's LEFT when omitted, and a located error for anything else.
TEST(TirFile, TyresideIsReadWrittenAndChecked) {
  EXPECT_EQ(parse_tir(minimal(), "s.tir").coefficients.side, TireSide::left);
  const TirFile right = parse_tir(minimal("FITTYP = 61\nTYRESIDE = 'Right'"), "s.tir");
  EXPECT_EQ(right.coefficients.side, TireSide::right);
  EXPECT_EQ(parse_tir(write_tir(right.coefficients), "w.tir").coefficients.side, TireSide::right);
  expect_error(minimal("FITTYP = 61\nTYRESIDE = 'BOTH'"),
               "e.tir:5:12: error: TYRESIDE = 'BOTH': expected 'LEFT' or 'RIGHT'");
}

// Keys and sections that MF-Tyre 6.1 files from fitting tools carry for ADAMS and the vertical and
// structural models: the known ones are not reported as unknown (a real file would print a screenful);
// a section this model does not compute gets one line.
TEST(TirFile, TheKeysOfFilesFromOtherToolsAreKnownNotUnknown) {
  const TirFile file = parse_tir(
      minimal("FITTYP = 61\nUSER_SUB_ID = 815\nN_TIRE_STATES = 4\nHMAX_LOCAL = 0.00025\nTIME_SWITCH_INTEG = 0.1\n"
              "[UNITS]\nLENGTH = 'meter'\nPRESSURE = 'pascal'\n[INERTIA]\nMASS = 17.4\nIXX = 0.4") +
          "[VERTICAL_FORCE_RANGE]\nFZMIN = 0\n",
      "o.tir");
  ASSERT_EQ(file.warnings.size(), 2U);
  EXPECT_EQ(file.warnings[0],
            "o.tir:12: warning: section [INERTIA] is not used by this tire model (not modelled); ignored");
  EXPECT_EQ(file.warnings[1],
            "o.tir:29: warning: section [VERTICAL_FORCE_RANGE] is not used by this tire model (not modelled); ignored");
}

// A preset names its .tir file, so the file is an input like any other: a device would be read for
// ever and a huge file would be held in memory whole. Both are refused before a byte is read.
TEST(TirFile, ADeviceOrAFileOverTheLimitIsRefusedBeforeItIsRead) {
  try {
    read_tir_file("/dev/zero");
    ADD_FAILURE() << "/dev/zero was read";
  } catch (const TirFileError& error) {
    EXPECT_NE(std::string(error.what()).find("/dev/zero: error: not a regular file"), std::string::npos)
        << error.what();
  }
  const std::filesystem::path big =
      std::filesystem::temp_directory_path() / ("hilemu-big-" + std::to_string(::getpid()) + ".tir");
  std::ofstream{big} << "[MDI_HEADER]\n";
  std::filesystem::resize_file(big, max_tir_file_bytes + 1);  // sparse: no disk used
  try {
    read_tir_file(big);
    ADD_FAILURE() << "a file over the limit was read";
  } catch (const TirFileError& error) {
    EXPECT_NE(std::string(error.what()).find("more than the limit of 16777216 bytes"), std::string::npos)
        << error.what();
  }
  std::filesystem::remove(big);
}

TEST(TirFile, TheBytesReadAreKeptForTheRecordingsDigest) {
  std::ifstream in{shipped, std::ios::binary};
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  EXPECT_EQ(read_tir_file(shipped).text, bytes);
}

}  // namespace
}  // namespace hilemu::emulator
