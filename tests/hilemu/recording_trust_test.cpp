// A recording is an untrusted input (label unit; issue 10.7): someone mails you a directory and you
// run `hilemu replay DIR --check`. Its config.toml names files and values; none of them may hang the
// replay (/dev/zero, a FIFO), cost unbounded time or memory (a huge file), print the digest of a
// file that is no DBC, mapping or preset (/etc/shadow), or turn a preset name into a path. Every
// refusal is located at the key in config.toml and has exit status 2. Each command runs under
// `timeout 20`: a replay that would hang fails the test with status 124 instead of blocking ctest.

#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hil/data_directories.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/sha256.hpp"
#include "tests/hilemu/replay_support.hpp"

namespace hilemu::hil {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::run_hilemu;
using testing::ScratchDirectory;

constexpr const char* bounded = "timeout 20";

// config.toml of a recording, edited one key at a time as someone else's recording might be.
class UntrustedRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto run =
        testing::record_in_process(recording_.path(), testing::load_schedule(testing::shipped_drive_log(), 200ms), 200);
    ASSERT_EQ(run.recorded.dropped_ticks, 0U);
  }
  fs::path config_file() const { return recording_.path() / "config.toml"; }
  // Sets `key = value` (TOML text) in `[table]` (the first `[[buses]]` for "buses"), replacing the
  // key's line or adding one; returns "config.toml:LINE:COLUMN" of the value, as errors locate it.
  std::string set_key(const std::string& table, const std::string& key, const std::string& value) {
    std::string text = testing::read_file(config_file());
    const std::size_t section = text.find(table == "buses" ? "\n[[buses]]" : "\n[" + table + "]");
    EXPECT_NE(section, std::string::npos) << table;
    const std::size_t section_end = std::min(text.find("\n[", section + 1), text.size());
    std::size_t line = text.find("\n" + key + " = ", section + 1);
    if (line < section_end) {
      ++line;
      text.replace(line, text.find('\n', line) - line, key + " = " + value);
    } else {
      line = text.find('\n', section + 1) + 1;
      text.insert(line, key + " = " + value + "\n");
    }
    testing::write_file(config_file(), text);
    const auto line_number = std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(line), '\n') + 1;
    return config_file().string() + ":" + std::to_string(line_number) + ":" + std::to_string(key.size() + 4);
  }
  testing::CommandResult replay_check(const std::string& before = "") const {
    return run_hilemu("replay '" + recording_.path().string() + "' --check", before + bounded);
  }

  ScratchDirectory recording_{"untrusted-recording"};
  ScratchDirectory scratch_{"untrusted-scratch"};
};

// A key no hilemu writes is an edit: `frction = 0.3` under [options] replayed as if absent (a misspelt
// friction), where every other input file refuses an unknown key.
TEST_F(UntrustedRecording, AKeyNoHilemuWritesIsRefusedWithTheClosestName) {
  const std::string at = set_key("options", "frction", "0.3");
  const std::string key_at = at.substr(0, at.rfind(':')) + ":1";
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(key_at + ": error: unknown key 'options.frction' (did you mean 'friction'?); no hilemu "
                                        "writes it (the file was edited)"),
            std::string::npos)
      << result.output;
}

TEST_F(UntrustedRecording, DevZeroAsTheDbcIsRefusedAtOnceNotHashedForever) {
  const std::string at = set_key("dbc", "path", "\"/dev/zero\"");
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(at + ": error: dbc.path: DBC /dev/zero is a character device, not a regular file"),
            std::string::npos)
      << result.output;
}

TEST_F(UntrustedRecording, AFifoAsTheMappingIsRefusedAtOnceNotWaitedOn) {
  const fs::path fifo = scratch_ / "mapping.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string at = set_key("mapping", "path", "'" + fifo.string() + "'");
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(at + ": error: mapping.path: mapping " + fifo.string() +
                               " is a FIFO (named pipe), not a regular file"),
            std::string::npos)
      << result.output;
}

TEST_F(UntrustedRecording, AConfigTomlThatIsAFifoIsRefusedAtOnce) {
  fs::remove(config_file());
  ASSERT_EQ(::mkfifo(config_file().c_str(), 0600), 0);
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find("config.toml: error: is a FIFO (named pipe), not a regular file"), std::string::npos)
      << result.output;
}

// The logs are the recording's own files, streamed line by line: one linked to /dev/zero was read
// without end.
TEST_F(UntrustedRecording, AnInputLogLinkedToDevZeroIsRefusedAtOnce) {
  const fs::path input = recording_.path() / "input.log";
  fs::remove(input);
  fs::create_symlink("/dev/zero", input);
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(input.string() + ": error: is a character device, not a regular file"),
            std::string::npos)
      << result.output;
}

TEST_F(UntrustedRecording, ADirectoryAsTheVehiclePresetIsRefusedWithItsLocation) {
  const std::string at = set_key("vehicle", "path", "'" + scratch_.path().string() + "'");
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(at + ": error: vehicle.path: vehicle preset " + scratch_.path().string() +
                               " is a directory, not a regular file"),
            std::string::npos)
      << result.output;
}

// A recording that carries its files (dbc.path = "vehicle.dbc") replays wherever it is unpacked and
// from any current directory: relative paths are the recording's, not the shell's.
TEST_F(UntrustedRecording, ARelativePathIsResolvedAgainstTheRecordingNotTheCurrentDirectory) {
  const std::string dbc = testing::read_file(fs::path(HILEMU_SOURCE_DIR) / "dbc/hilemu_vehicle.dbc");
  testing::write_file(recording_.path() / "vehicle.dbc", dbc);
  set_key("dbc", "path", "\"vehicle.dbc\"");
  // The current directory holds another vehicle.dbc: it must not be the one read.
  testing::write_file(scratch_ / "vehicle.dbc", dbc + "\nCM_ \"not the recorded file\";\n");
  const auto result = replay_check("cd '" + scratch_.path().string() + "' && ");
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("identical to the recording"), std::string::npos) << result.output;
}

// `[vehicle] name` is only ever looked up in the data directories (when the recorded path is gone):
// a name with `..` or '/' is no preset name, never a path to open and digest.
TEST_F(UntrustedRecording, AVehicleNameWithDotDotIsRefusedNeverOpenedAsAPath) {
  set_key("vehicle", "path", "'/nonexistent/recorded/semar_t.toml'");
  const std::string at = set_key("vehicle", "name", "'../../../../etc/passwd'");
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(at + ": error: vehicle.name '../../../../etc/passwd' is not a preset name (it holds "
                                    "a path separator)"),
            std::string::npos)
      << result.output;
  EXPECT_EQ(result.output.find(sha256_file("/etc/passwd")), std::string::npos) << "digest of /etc/passwd printed";
}

TEST_F(UntrustedRecording, AVehicleNameThatIsAPresetNameStillFindsTheShippedPreset) {
  set_key("vehicle", "path", "'/nonexistent/recorded/semar_t.toml'");
  set_key("vehicle", "name", "'semar_t'");
  const auto result = replay_check();
  EXPECT_EQ(result.status, 0) << result.output;
}

// A sparse 65 MiB file costs no disk; hashing it cost 65 MiB of reads and then a printed digest.
TEST_F(UntrustedRecording, AFileOverTheSizeLimitIsRefusedWithItsSizeAndTheLimit) {
  const fs::path big = scratch_ / "big.dbc";
  testing::write_file(big, "");
  fs::resize_file(big, std::uint64_t{65} << 20);
  const std::string at = set_key("dbc", "path", "'" + big.string() + "'");
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(at + ": error: dbc.path: DBC " + big.string() +
                               " is 65 MiB (68157440 bytes), more than the limit of 64 MiB for this file"),
            std::string::npos)
      << result.output;
}

// A recording naming a secret (/etc/shadow, ~/.ssh/id_ed25519) must not print its SHA-256: a file
// that is not the recorded one and does not load as a DBC gives the DBC's load error only.
TEST_F(UntrustedRecording, AFileThatIsNoDbcGivesItsLoadErrorNotItsDigest) {
  const fs::path secret = scratch_ / "shadow";
  testing::write_file(secret, "root:$6$salt$hash:19000:0:99999:7:::\n");
  set_key("dbc", "path", "'" + secret.string() + "'");
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find(secret.string() + ":1:1: error: unknown statement"), std::string::npos) << result.output;
  EXPECT_EQ(result.output.find(sha256_file(secret)), std::string::npos) << "the digest was printed";
  EXPECT_EQ(result.output.find("has changed since the recording"), std::string::npos) << result.output;
}

// A changed file that does load is still refused, with both digests (it is a DBC: no secret).
TEST_F(UntrustedRecording, AChangedDbcThatLoadsIsRefusedWithBothDigests) {
  const fs::path copy = scratch_ / "vehicle.dbc";
  testing::write_file(copy, testing::read_file(fs::path(HILEMU_SOURCE_DIR) / "dbc/hilemu_vehicle.dbc") + "\n");
  set_key("dbc", "path", "'" + copy.string() + "'");
  const auto result = replay_check();
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find("the DBC " + copy.string() + " has changed since the recording"), std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find(sha256_file(copy) + " now"), std::string::npos) << result.output;
}

// An override on the command line is the user's own file, but still read as a regular file only.
TEST_F(UntrustedRecording, AnOverrideThatIsDevZeroIsRefusedAtOnce) {
  const auto result = run_hilemu("replay '" + recording_.path().string() + "' --check --dbc /dev/zero", bounded);
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find("--dbc: DBC /dev/zero is a character device, not a regular file"), std::string::npos)
      << result.output;
}

// Only a bare name is looked up (in the data directories); anything emulator::find_preset would
// open as a path, or that would cut or garble a path, is not a preset name.
TEST(PresetName, OnlyABareNameIsOne) {
  EXPECT_EQ(preset_name_problem("semar_t"), "");
  EXPECT_EQ(preset_name_problem("compact-2"), "");
  for (const std::string& name :
       {std::string(), std::string("."), std::string(".."), std::string("../semar_t"), std::string("/etc/passwd"),
        std::string("a\\b"), std::string("semar_t.toml"), std::string("semar\0t", 7), std::string("semar\x1b[2J")}) {
    EXPECT_NE(preset_name_problem(name), "") << name;
  }
}

// --- every other value of config.toml --------------------------------------------------------------

struct BadValue {
  const char* table;
  const char* key;
  const char* value;
  const char* message;  // after "config.toml:LINE:COLUMN: error: "
};

class UntrustedValue : public UntrustedRecording, public ::testing::WithParamInterface<BadValue> {};

TEST_P(UntrustedValue, IsALocatedErrorWithExitTwo) {
  const BadValue& bad = GetParam();
  const std::string at = set_key(bad.table, bad.key, bad.value);
  std::string error = "(no error)";
  try {
    read_config(config_file());
  } catch (const RecordingError& thrown) {
    error = thrown.what();
  }
  EXPECT_EQ(error.rfind(at + ": error: " + bad.message, 0), 0U) << error;
}

INSTANTIATE_TEST_SUITE_P(
    Config, UntrustedValue,
    ::testing::Values(
        // The step drives tick arithmetic: 0, negative or huge steps are no run's.
        BadValue{"options", "step_ns", "0", "options.step_ns = 0 is outside [100000, 10000000] ns"},
        BadValue{"options", "step_ns", "9223372036854775807", "options.step_ns = 9223372036854775807 is outside"},
        BadValue{"options", "step_s", "1e300", "'options.step_s' = 1e+300 is outside [0.0001, 0.01]"},
        BadValue{"options", "speed_kmh", "nan", "'options.speed_kmh' = nan is outside [0, 400]"},
        BadValue{"options", "friction", "-1.0", "'options.friction' = -1 is outside (0, 2]"},
        BadValue{"options", "buffer_entries", "-1", "'options.buffer_entries' must be a count"},
        BadValue{"vehicle", "model", "'unicycle'", "'vehicle.model' is 'unicycle', not one of two_track, bicycle"},
        // Names end up in every output line and in messages on a terminal.
        BadValue{"buses", "interface", "'vcan0123456789ab'", "'buses.interface' must be a CAN interface name"},
        BadValue{"buses", "interface", "'../can0'", "'buses.interface' must be a CAN interface name"},
        BadValue{"buses", "interface", "'can 0'", "'buses.interface' must be a CAN interface name"},
        BadValue{"dbc", "path", "\"\"", "'dbc.path' must be a non-empty string"},
        BadValue{"dbc", "path", "\"/etc/passwd\\u0000.dbc\"", "'dbc.path' must be a string without NUL"},
        BadValue{"mapping", "name", "\"\\u001b[2Jx\"", "'mapping.name' must be a string without NUL or control"},
        BadValue{"vehicle", "sha256", "'abc'", "'vehicle.sha256' must be a SHA-256"}));

}  // namespace
}  // namespace hilemu::hil
