// Decoding frames into physical values and encoding physical values into frames, with byte
// patterns worked out by hand from the DBC bit numbering.

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "dbc/parser.hpp"
#include "tests/dbc/test_support.hpp"

namespace hilemu::dbc {
namespace {

constexpr std::string_view database_text = R"DBC(
BO_ 291 Intel: 8 A
 SG_ Unsigned16 : 0|16@1+ (0.01,0) [0|655.35] "km/h" B
 SG_ Signed12 : 16|12@1- (0.25,0) [-512|511.75] "Nm" B
 SG_ Nibble : 28|4@1+ (1,0) [1|10] "" B
 SG_ Byte : 32|8@1+ (1,0) [0|1000] "" B
 SG_ Flag : 40|1@1+ (1,0) [0|1] "" B

BO_ 292 Motorola: 8 A
 SG_ Big16 : 7|16@0+ (1,0) [0|0] "" B
 SG_ Big12 : 19|12@0- (1,0) [0|0] "" B

BO_ 293 Floats: 12 A
 SG_ F32 : 0|32@1- (1,0) [0|0] "" B
 SG_ F64 : 32|64@1- (1,0) [0|0] "" B

BO_ 2147484000 Mux: 8 A
 SG_ Page M : 0|8@1+ (1,0) [0|0] "" B
 SG_ Always : 56|8@1+ (1,0) [0|0] "" B
 SG_ P0 m0 : 8|16@1+ (1,0) [0|0] "" B
 SG_ P1 m1 : 8|8@1+ (1,0) [0|0] "" B
 SG_ Sub m2M : 8|8@1+ (1,0) [0|0] "" B
 SG_ Deep m3 : 16|8@1+ (1,0) [0|0] "" B

BO_ 295 Wide: 8 A
 SG_ All64 : 0|64@1+ (1,0) [0|0] "" B

BO_ 297 WideSigned: 8 A
 SG_ Signed64 : 7|64@0- (1,0) [0|0] "" B

BO_ 296 Start: 2 A
 SG_ WithStart : 0|8@1+ (1,0) [10|20] "" B
 SG_ NoStart : 8|8@1+ (1,-5) [1|100] "" B

BA_DEF_ SG_ "GenSigStartValue" INT 0 255;
BA_ "GenSigStartValue" SG_ 296 WithStart 15;
SIG_VALTYPE_ 293 F32 : 1;
SIG_VALTYPE_ 293 F64 : 2;
SG_MUL_VAL_ 2147484000 Deep Sub 3-5;
SG_MUL_VAL_ 2147484000 Sub Page 2-2;
VAL_ 291 Signed12 -1 "Error" 0 "Zero" ;
)DBC";

Frame frame_of(const Message& message, std::vector<std::uint8_t> bytes) {
  Frame frame = message.empty_frame();
  frame.length = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), frame.data.begin());
  return frame;
}

std::vector<std::uint8_t> bytes_of(const Frame& frame) {
  return {frame.data.begin(), frame.data.begin() + frame.length};
}

class Codec : public ::testing::Test {
 protected:
  void SetUp() override {
    LoadResult result = test::load_text(database_text);
    ASSERT_TRUE(result.ok()) << test::describe(result);
    ASSERT_TRUE(result.diagnostics.empty()) << test::describe(result);
    database_ = std::move(*result.database);
    values_.assign(database_.max_signal_count(), -999.0);
    states_.assign(database_.max_signal_count(), SignalState::missing);
  }
  const Message& message(std::string_view name) { return *database_.find_message(name); }
  DecodeResult decode(const Frame& frame) { return database_.decode(frame, values_, states_); }

  Database database_;
  std::vector<double> values_;
  std::vector<SignalState> states_;
};

TEST_F(Codec, IntelSignalsDecodeFromTheLowByteUp) {
  const Message& intel = message("Intel");
  const DecodeResult result = decode(frame_of(intel, {0x39, 0x30, 0xFB, 0x7F, 0xC8, 0x01, 0x00, 0x00}));
  ASSERT_EQ(result.status, DecodeStatus::ok);
  EXPECT_EQ(result.message, &intel);
  EXPECT_EQ(result.valid_signals, 5U);
  EXPECT_DOUBLE_EQ(values_[0], 123.45);  // 0x3039 * 0.01
  EXPECT_DOUBLE_EQ(values_[1], -1.25);   // 0xFFB = -5, * 0.25
  EXPECT_EQ(values_[2], 7.0);
  EXPECT_EQ(values_[3], 200.0);
  EXPECT_EQ(values_[4], 1.0);
  EXPECT_EQ(*intel.signals()[1].value_descriptions().find(intel.signals()[1].raw_to_integer(0xFFF)), "Error");
}

TEST_F(Codec, IntelSignalsEncodeToTheSameBytes) {
  const Message& intel = message("Intel");
  Frame frame;
  const std::vector<double> values = {123.45, -1.25, 7, 200, 1};
  ASSERT_TRUE(intel.encode(values, frame));
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{0x39, 0x30, 0xFB, 0x7F, 0xC8, 0x01, 0x00, 0x00}));
  EXPECT_EQ(frame.id, 291U);
  EXPECT_FALSE(frame.extended);
  EXPECT_FALSE(frame.fd);
}

TEST_F(Codec, MotorolaSignalsDecodeFromTheirMostSignificantBitDown) {
  const Message& motorola = message("Motorola");
  decode(frame_of(motorola, {0x12, 0x34, 0x0F, 0xFE, 0, 0, 0, 0}));
  EXPECT_EQ(values_[0], 0x1234);
  EXPECT_EQ(values_[1], -2.0);  // bits 3..0 of byte 2, then byte 3: 0xFFE
  Frame frame;
  ASSERT_TRUE(motorola.encode(std::vector<double>{0x1234, -2}, frame));
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{0x12, 0x34, 0x0F, 0xFE, 0, 0, 0, 0}));
}

TEST_F(Codec, IeeeFloatAndDoubleSignalsInACanFdFrame) {
  const Message& floats = message("Floats");
  Frame frame;
  ASSERT_TRUE(floats.encode(std::vector<double>{1.5, -2.0}, frame));
  EXPECT_TRUE(frame.fd) << "a 12-byte payload is CAN FD";
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{0, 0, 0xC0, 0x3F, 0, 0, 0, 0, 0, 0, 0, 0xC0}));
  decode(frame);
  EXPECT_EQ(values_[0], 1.5);
  EXPECT_EQ(values_[1], -2.0);
  ASSERT_TRUE(floats.encode(std::vector<double>{NAN, INFINITY}, frame)) << "IEEE signals carry NaN and infinity";
  decode(frame);
  EXPECT_TRUE(std::isnan(values_[0]));
  EXPECT_EQ(values_[1], INFINITY);
  ASSERT_TRUE(floats.encode(std::vector<double>{-0.0, -0.0}, frame));
  decode(frame);
  EXPECT_TRUE(std::signbit(values_[0])) << "-0.0 keeps its sign through decode";
  EXPECT_TRUE(std::signbit(values_[1]));
  EXPECT_EQ(floats.encode(std::vector<double>{1e39, 0}, frame).status, EncodeStatus::not_representable)
      << "beyond float range";
}

TEST_F(Codec, EncodingRoundsToTheNearestRawValue) {
  const Signal& torque = message("Intel").signals()[1];  // factor 0.25
  std::uint64_t raw = 0;
  const auto raw_of = [&](double value) {
    EXPECT_EQ(torque.physical_to_raw(value, raw), EncodeStatus::ok) << value;
    return torque.raw_to_integer(raw);
  };
  EXPECT_EQ(raw_of(1.1), 4);      // 4.4
  EXPECT_EQ(raw_of(1.13), 5);     // 4.52
  EXPECT_EQ(raw_of(-1.13), -5);   // -4.52
  EXPECT_EQ(raw_of(-0.125), -1);  // exactly -0.5: halves go away from zero
  EXPECT_EQ(raw_of(0.125), 1);
}

TEST_F(Codec, ValuesOutsideTheRangeOrTheBitsAreRefusedWithTheSignalNamed) {
  const Message& intel = message("Intel");
  Frame frame;
  EncodeResult result = intel.encode(std::vector<double>{700, 0, 1, 0, 0}, frame);
  EXPECT_EQ(result.status, EncodeStatus::out_of_range);
  EXPECT_EQ(result.signal_index, 0U);
  result = intel.encode(std::vector<double>{0, 0, 0, 0, 0}, frame);
  EXPECT_EQ(result.status, EncodeStatus::out_of_range) << "Nibble's range starts at 1";
  EXPECT_EQ(result.signal_index, 2U);
  result = intel.encode(std::vector<double>{0, 0, 1, 300, 0}, frame);
  EXPECT_EQ(result.status, EncodeStatus::not_representable) << "300 is in [0, 1000] but not in 8 bits";
  EXPECT_EQ(result.signal_index, 3U);
  result = intel.encode(std::vector<double>{NAN, 0, 1, 0, 0}, frame);
  EXPECT_EQ(result.status, EncodeStatus::not_finite);
  EncodeOptions unchecked;
  unchecked.check_range = false;
  EXPECT_TRUE(intel.encode(std::vector<double>{0, 0, 0, 0, 0}, frame, unchecked));
  EXPECT_EQ(intel.encode(std::vector<double>{0, 0, 0, 300, 0}, frame, unchecked).status,
            EncodeStatus::not_representable);
  EXPECT_EQ(intel.encode(std::vector<double>{0, 0}, frame).status, EncodeStatus::too_few_values);
}

TEST_F(Codec, ValuesAtTheRangeEndsSurviveDecimalRounding) {
  // 655.35 / 0.01 is 65534.99999999999 in binary floating point: still raw 65535, still in range.
  const Message& intel = message("Intel");
  Frame frame;
  ASSERT_TRUE(intel.encode(std::vector<double>{655.35, 511.75, 10, 255, 1}, frame));
  EXPECT_EQ(frame.data[0], 0xFF);
  EXPECT_EQ(frame.data[1], 0xFF);
}

TEST_F(Codec, UnspecifiedSignalsTakeTheirStartValueWithoutRangeCheck) {
  const Message& start = message("Start");
  Frame frame;
  ASSERT_TRUE(start.encode(std::vector<std::optional<double>>{}, frame));
  // WithStart: GenSigStartValue 15; NoStart: raw 0 (physical -5, outside [1, 100], still written).
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{15, 0}));
  ASSERT_TRUE(start.encode(std::vector<std::optional<double>>{std::nullopt, 20.0}, frame));
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{15, 25}));
}

TEST_F(Codec, UnusedBitsTakeTheFillByte) {
  const Message& intel = message("Intel");
  Frame frame;
  EncodeOptions ones;
  ones.fill_byte = 0xFF;
  ASSERT_TRUE(intel.encode(std::vector<double>{0, 0, 1, 0, 0}, frame, ones));
  // Signals cover bits 0..40; bits 41..63 stay 1.
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{0, 0, 0, 0x10, 0, 0xFE, 0xFF, 0xFF}));
}

TEST_F(Codec, MultiplexedSignalsDecodeOnlyForTheirMultiplexerValue) {
  const Message& mux = message("Mux");
  EXPECT_EQ(decode(frame_of(mux, {0, 0x34, 0x12, 0, 0, 0, 0, 9})).status, DecodeStatus::ok);
  EXPECT_EQ(states_[0], SignalState::valid);
  EXPECT_EQ(values_[1], 9.0) << "Always is not multiplexed";
  EXPECT_EQ(states_[2], SignalState::valid);
  EXPECT_EQ(values_[2], 0x1234);
  EXPECT_EQ(states_[3], SignalState::inactive);
  EXPECT_EQ(states_[4], SignalState::inactive);
  EXPECT_EQ(states_[5], SignalState::inactive);

  decode(frame_of(mux, {2, 6, 0x77, 0, 0, 0, 0, 0}));  // Page 2 selects Sub; Sub 6 does not select Deep
  EXPECT_EQ(states_[4], SignalState::valid);
  EXPECT_EQ(states_[5], SignalState::inactive);
  const DecodeResult deep = decode(frame_of(mux, {2, 4, 0x77, 0, 0, 0, 0, 0}));
  EXPECT_EQ(states_[5], SignalState::valid) << "extended multiplexing: Page 2 -> Sub 4 -> Deep";
  EXPECT_EQ(values_[5], 0x77);
  EXPECT_EQ(deep.valid_signals, 4U);                   // Page, Always, Sub, Deep
  decode(frame_of(mux, {1, 4, 0x77, 0, 0, 0, 0, 0}));  // Page 1: Sub absent, so Deep too
  EXPECT_EQ(states_[3], SignalState::valid);
  EXPECT_EQ(states_[5], SignalState::inactive);
}

TEST_F(Codec, MultiplexedEncodingWritesOnlyTheSelectedBranch) {
  const Message& mux = message("Mux");
  Frame frame;
  std::vector<std::optional<double>> values(mux.signals().size());
  values[0] = 2;     // Page
  values[1] = 9;     // Always
  values[4] = 4;     // Sub
  values[5] = 0x77;  // Deep
  ASSERT_TRUE(mux.encode(values, frame));
  EXPECT_TRUE(frame.extended);
  EXPECT_EQ(frame.id, 0x160U);
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{2, 4, 0x77, 0, 0, 0, 0, 9}));
  values[3] = 1;  // P1, which Page 2 does not select
  const EncodeResult result = mux.encode(values, frame);
  EXPECT_EQ(result.status, EncodeStatus::inactive_signal);
  EXPECT_EQ(result.signal_index, 3U);
  // With a value for every signal, the unselected ones are simply ignored.
  ASSERT_TRUE(mux.encode(std::vector<double>{2, 9, 0xFFFF, 0xEE, 4, 0x77}, frame));
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{2, 4, 0x77, 0, 0, 0, 0, 9}));
}

TEST_F(Codec, AShortFrameIsReportedAndOnlyItsSignalsAreDecoded) {
  const Message& intel = message("Intel");
  const DecodeResult result = decode(frame_of(intel, {0x39, 0x30, 0xFB}));
  EXPECT_EQ(result.status, DecodeStatus::short_frame);
  EXPECT_EQ(result.valid_signals, 1U);
  EXPECT_EQ(states_[0], SignalState::valid);
  EXPECT_DOUBLE_EQ(values_[0], 123.45);
  EXPECT_EQ(states_[1], SignalState::missing) << "Signed12 needs byte 3";
  EXPECT_EQ(values_[1], -999.0) << "left unchanged";
  // A multiplexer beyond the end leaves its signals undeterminable: missing, not inactive.
  const Message& mux = message("Mux");
  decode(frame_of(mux, {}));
  EXPECT_EQ(states_[2], SignalState::missing);
}

TEST_F(Codec, RemoteFramesUnknownIdsAndSmallStorage) {
  const Message& intel = message("Intel");
  Frame remote = intel.empty_frame();
  remote.remote = true;
  EXPECT_EQ(decode(remote).status, DecodeStatus::remote_frame);
  Frame unknown = intel.empty_frame();
  unknown.id = 0x7FF;
  const DecodeResult missing = decode(unknown);
  EXPECT_EQ(missing.status, DecodeStatus::unknown_message);
  EXPECT_EQ(missing.message, nullptr);
  Frame wrong_format = intel.empty_frame();
  wrong_format.extended = true;
  EXPECT_EQ(decode(wrong_format).status, DecodeStatus::unknown_message) << "29-bit 0x123 is not 11-bit 0x123";
  std::vector<double> two(2);
  std::vector<SignalState> two_states(2);
  EXPECT_EQ(intel.decode(intel.empty_frame(), two, two_states).status, DecodeStatus::storage_too_small);
}

TEST_F(Codec, SixtyFourBitRawValuesAreExact) {
  const Message& wide = message("Wide");
  Frame frame = frame_of(wide, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE});
  const Signal& all = wide.signals()[0];
  EXPECT_EQ(all.extract_raw(frame), 0xFEFFFFFFFFFFFFFFULL);
  all.insert_raw(0x0123456789ABCDEFULL, frame);
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{0xEF, 0xCD, 0xAB, 0x89, 0x67, 0x45, 0x23, 0x01}));
  const Signal& signed64 = message("WideSigned").signals()[0];
  Frame big = frame_of(message("WideSigned"), {0x80, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(signed64.raw_to_integer(signed64.extract_raw(big)), INT64_MIN);
  std::uint64_t raw = 0;
  EXPECT_EQ(signed64.physical_to_raw(-9223372036854775808.0, raw), EncodeStatus::ok);
  EXPECT_EQ(raw, 0x8000000000000000ULL);
  EXPECT_EQ(signed64.physical_to_raw(9223372036854775808.0, raw), EncodeStatus::not_representable);
  EXPECT_EQ(all.physical_to_raw(18446744073709551616.0, raw), EncodeStatus::not_representable);
  EXPECT_EQ(all.physical_to_raw(18446744073709549568.0, raw), EncodeStatus::ok);
}

TEST_F(Codec, SingleSignalPatchLeavesTheRestOfTheFrame) {
  // The application writes CRC and counter into an encoded frame this way.
  const Message& intel = message("Intel");
  Frame frame;
  ASSERT_TRUE(intel.encode(std::vector<double>{123.45, -1.25, 7, 200, 1}, frame));
  ASSERT_EQ(intel.signals()[3].encode(17, frame), EncodeStatus::ok);
  EXPECT_EQ(bytes_of(frame), (std::vector<std::uint8_t>{0x39, 0x30, 0xFB, 0x7F, 0x11, 0x01, 0x00, 0x00}));
  EXPECT_EQ(intel.signals()[3].encode(1e6, frame), EncodeStatus::out_of_range);
  EXPECT_EQ(frame.data[4], 0x11) << "unchanged on failure";
}

TEST_F(Codec, LookupByIdFindsEveryMessageAndNothingElse) {
  for (std::uint32_t id = 0; id < 0x800; ++id) {
    const Message* found = database_.find_message(id, false);
    const bool defined = id == 291 || id == 292 || id == 293 || id == 295 || id == 296 || id == 297;
    EXPECT_EQ(found != nullptr, defined) << id;
    if (found != nullptr) {
      EXPECT_EQ(found->id(), id);
    }
  }
  EXPECT_EQ(database_.find_message(0x160, true)->name(), "Mux");
  EXPECT_EQ(database_.find_message(0x161, true), nullptr);
  EXPECT_EQ(database_.find_message(0x1FFFFFFF, true), nullptr);
  EXPECT_EQ(database_.find_message(0xFFFFFFFF, false), nullptr);
}

}  // namespace
}  // namespace hilemu::dbc
