// The per-frame paths allocate nothing: id lookup, decode of every signal, encode from all or some
// values, single-signal patching. Loading and setup may allocate; the loops below may not.

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <random>
#include <vector>

#include "dbc/parser.hpp"
#include "tests/support/allocation_counter.hpp"

#ifdef HILEMU_SHARED_DIR
#include "tests/dbc/corpus.hpp"
#endif

namespace hilemu::dbc {
namespace {

// Runs every per-frame operation over every message of `database` and returns the allocations.
std::size_t allocations_per_frame_work(const Database& database) {
  std::vector<double> values(database.max_signal_count());
  std::vector<SignalState> states(database.max_signal_count());
  std::vector<Frame> frames;
  std::vector<std::vector<std::optional<double>>> partial;
  std::mt19937_64 random(1);
  for (const Message& message : database.messages()) {
    if (!message.has_frame_id() || message.length() > 64) continue;
    Frame frame = message.empty_frame();
    for (std::size_t i = 0; i < frame.length; ++i) frame.data[i] = static_cast<std::uint8_t>(random());
    frames.push_back(frame);
    partial.emplace_back(message.signals().size());
  }
  std::vector<std::vector<double>> decoded;
  for (const Frame& frame : frames) {
    const Message* message = database.find_message(frame);
    message->decode(frame, values, states);
    decoded.emplace_back(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(message->signals().size()));
  }

  test_support::AllocationCounter counter;
  EncodeOptions unchecked;
  unchecked.check_range = false;
  for (int pass = 0; pass < 10; ++pass) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      Frame frame = frames[i];
      frame.data[0] = static_cast<std::uint8_t>(frame.data[0] + pass);
      const DecodeResult result = database.decode(frame, values, states);
      const Message& message = *result.message;
      Frame encoded;
      message.encode(decoded[i], encoded, unchecked);
      message.encode(partial[i], encoded);
      for (const Signal& signal : message.signals()) {
        if (!signal.fits_in(encoded.length)) continue;
        signal.insert_raw(signal.extract_raw(frame), encoded);
        signal.encode(signal.decode(frame), encoded, false);
      }
    }
  }
  return counter.allocations();
}

TEST(NoAllocation, CounterSeesAllocations) {
  static int* volatile escaped = nullptr;  // the compiler may not elide an allocation that escapes
  test_support::AllocationCounter counter;
  escaped = new int(3);
  delete escaped;
  EXPECT_EQ(counter.allocations(), 1U) << "the counter itself must work, or the tests below prove nothing";
}

TEST(NoAllocation, PerFrameWorkOnTheShippedDatabase) {
  const LoadResult result = load_file(std::filesystem::path(HILEMU_SOURCE_DIR) / "dbc" / "hilemu_vehicle.dbc");
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(allocations_per_frame_work(*result.database), 0U);
}

TEST(NoAllocation, PerFrameWorkWithMultiplexingExtendedIdsAndCanFd) {
  const LoadResult result = parse(
      "BO_ 2147484000 Mux: 8 A\n SG_ Page M : 0|8@1+ (1,0) [0|0] \"\" B\n SG_ P0 m0 : 8|16@1+ (1,0) [0|0] \"\" B\n"
      " SG_ Sub m1M : 8|8@1+ (1,0) [0|0] \"\" B\n SG_ Deep m3 : 16|8@1+ (1,0) [0|0] \"\" B\n"
      "SG_MUL_VAL_ 2147484000 Deep Sub 3-5;\n"
      "BO_ 700 Fd: 64 A\n SG_ Wide : 3|64@1- (0.5,1) [0|0] \"\" B\n SG_ Float : 100|32@1- (1,0) [0|0] \"\" B\n"
      "SIG_VALTYPE_ 700 Float : 1;\n");
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(allocations_per_frame_work(*result.database), 0U);
}

#ifdef HILEMU_SHARED_DIR
TEST(NoAllocationCorpus, PerFrameWorkOnTheBenchmarkDatabases) {
  if (!test::shared_corpus_present()) GTEST_SKIP() << test::missing_corpus_message();
  for (const char* name : {"opendbc_generated/honda_civic_hatchback_ex_2017_can_generated.dbc",
                           "opendbc_generated/toyota_nodsu_pt_generated.dbc",
                           "opendbc_generated/hyundai_canfd_generated.dbc", "opendbc/vw_mqb.dbc"}) {
    const LoadResult result = load_file(test::shared_directory() / "dbc" / name);
    ASSERT_TRUE(result.ok()) << name;
    EXPECT_EQ(allocations_per_frame_work(*result.database), 0U) << name;
  }
}
#endif

}  // namespace
}  // namespace hilemu::dbc
