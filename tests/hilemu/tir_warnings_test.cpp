// A preset whose .tir file has a key the reader does not know: `hilemu replay` and the live set-up
// (`hilemu run` logs Setup::warnings) say so once, at the .tir file's line, and go ahead.
// (`hilemu scenario`: tests/hilemu/scenario_command_test.cpp.)

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "hil/session_setup.hpp"
#include "tests/hilemu/replay_support.hpp"

namespace hilemu::hil {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDirectory;

// volvo_s90 with its shipped .tir copied next to it plus one unknown key; returns that key's warning.
std::string write_preset_with_unknown_tir_key(const ScratchDirectory& directory) {
  const fs::path source{HILEMU_SOURCE_DIR};
  std::string preset = testing::read_file(source / "emulator/presets/volvo_s90.toml");
  const std::string shipped = "\"volvo_s90_245_45r18.tir\"";
  const std::size_t at = preset.find(shipped);
  if (at == std::string::npos) throw std::logic_error("volvo_s90.toml names no .tir file");
  preset.replace(at, shipped.size(), "\"extra.tir\"");
  testing::write_file(directory / "s90.toml", preset);
  std::istringstream tir{testing::read_file(source / "emulator/tires/data/volvo_s90_245_45r18.tir")};
  std::string extra;
  int line = 0, inserted_at = 0;
  for (std::string text; std::getline(tir, text);) {
    extra += text + '\n';
    ++line;
    if (text.rfind("[LATERAL_COEFFICIENTS]", 0) == 0) {
      extra += "PKY99 = 1.0\n";
      inserted_at = ++line;
    }
  }
  testing::write_file(directory / "extra.tir", extra);
  return (directory / "extra.tir").string() + ":" + std::to_string(inserted_at) +
         ": warning: unknown key 'PKY99' in [LATERAL_COEFFICIENTS]; ignored";
}

std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t count = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++count;
  return count;
}

TEST(TirWarnings, TheLiveSetUpCarriesTheTirFilesWarningOnce) {
  ScratchDirectory directory("tir-warnings-setup");
  const std::string warning = write_preset_with_unknown_tir_key(directory);
  SetupOptions options;
  options.vehicle = (directory / "s90.toml").string();
  const hil::Setup setup = load_setup(options);
  std::string all;
  for (const std::string& text : setup.warnings) all += text + '\n';
  EXPECT_EQ(occurrences(all, warning), 1u) << all;
}

TEST(TirWarnings, ReplayPrintsTheTirFilesWarningOnceAndReplays) {
  ScratchDirectory directory("tir-warnings-replay");
  const std::string warning = write_preset_with_unknown_tir_key(directory);
  const testing::CommandResult result =
      testing::run_hilemu("replay '" + testing::shipped_drive_log().string() +
                          "' --duration 1 --out /dev/null --vehicle '" + (directory / "s90.toml").string() + "'");
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_EQ(occurrences(result.output, warning), 1u) << result.output;
}

}  // namespace
}  // namespace hilemu::hil
