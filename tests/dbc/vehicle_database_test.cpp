// dbc/hilemu_vehicle.dbc, the database the emulator ships with: it loads without any diagnostic,
// keeps the ids colleagues rely on, and has what an ECU under test checks (counter, CRC, cycle).

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "dbc/parser.hpp"
#include "tests/dbc/test_support.hpp"

namespace hilemu::dbc {
namespace {

class VehicleDatabase : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    result_ = new LoadResult(load_file(std::filesystem::path(HILEMU_SOURCE_DIR) / "dbc" / "hilemu_vehicle.dbc"));
  }
  static void TearDownTestSuite() { delete result_; }
  const Database& database() const { return *result_->database; }
  const Message& message(std::uint32_t id) const {
    const Message* found = database().find_message(id, false);
    EXPECT_NE(found, nullptr) << std::hex << id;
    return *found;
  }
  static LoadResult* result_;
};
LoadResult* VehicleDatabase::result_ = nullptr;

TEST_F(VehicleDatabase, LoadsWithoutAnyDiagnostic) {
  ASSERT_TRUE(result_->ok()) << test::describe(*result_);
  EXPECT_TRUE(result_->diagnostics.empty()) << test::describe(*result_);
  EXPECT_EQ(database().bus_type(), "CAN");
}

TEST_F(VehicleDatabase, MessagesHaveTheFixedIdsNamesAndSenders) {
  ASSERT_TRUE(result_->ok());
  struct Expected {
    std::uint32_t id;
    const char* name;
    const char* sender;
    int cycle_ms;
  };
  const Expected expected[] = {{0x100, "DRIVER_STEERING", "DRIVER", 10},
                               {0x101, "DRIVER_PEDALS", "DRIVER", 10},
                               {0x120, "ESC_BRAKE_REQUEST", "ESC", 10},
                               {0x121, "EPS_ASSIST_REQUEST", "EPS", 10},
                               {0x122, "ESC_STATUS", "ESC", 100},
                               {0x200, "WHEEL_SPEEDS", "HILEMU", 10},
                               {0x210, "YAW_ACCEL", "HILEMU", 10},
                               {0x220, "STEERING_ANGLE_SENSOR", "HILEMU", 10},
                               {0x230, "VEHICLE_SPEED", "HILEMU", 10},
                               {0x300, "GROUND_TRUTH_ATTITUDE", "HILEMU", 10},
                               {0x301, "GROUND_TRUTH_POSITION", "HILEMU", 10},
                               {0x3F0, "EMULATOR_STATUS", "HILEMU", 100}};
  EXPECT_EQ(database().messages().size(), std::size(expected));
  for (const Expected& entry : expected) {
    const Message& found = message(entry.id);
    EXPECT_EQ(found.name(), entry.name);
    EXPECT_EQ(found.senders(), std::vector<std::string>{entry.sender}) << entry.name;
    ASSERT_TRUE(found.cycle_time().has_value()) << entry.name;
    EXPECT_EQ(found.cycle_time()->count(), entry.cycle_ms) << entry.name;
    EXPECT_EQ(found.send_type(), "Cyclic") << entry.name;
    EXPECT_FALSE(found.is_fd()) << entry.name;
    EXPECT_LE(found.length(), 8U) << entry.name;
  }
}

TEST_F(VehicleDatabase, EveryFrameAnEcuChecksHasAFourBitCounterAndAnEightBitCrc) {
  ASSERT_TRUE(result_->ok());
  for (const Message& found : database().messages()) {
    if (found.name().rfind("GROUND_TRUTH", 0) == 0) continue;  // for test scripts, not checked by ECUs
    const Signal* counter = found.find_signal(found.name() + "_Counter");
    const Signal* crc = found.find_signal(found.name() + "_CRC");
    ASSERT_NE(counter, nullptr) << found.name();
    ASSERT_NE(crc, nullptr) << found.name();
    EXPECT_EQ(counter->length(), 4U);
    EXPECT_EQ(crc->length(), 8U);
    EXPECT_FALSE(counter->is_multiplexed()) << "present on every page";
    EXPECT_FALSE(crc->is_multiplexed());
  }
}

TEST_F(VehicleDatabase, EverySignalIsDocumentedAndNoBitsOverlap) {
  ASSERT_TRUE(result_->ok());
  for (const Message& found : database().messages()) {
    EXPECT_FALSE(found.comment().empty()) << found.name();
    for (const Signal& signal : found.signals()) {
      EXPECT_FALSE(signal.comment().empty()) << found.name() << "." << signal.name();
      EXPECT_TRUE(signal.fits_in(found.length())) << signal.name();
      EXPECT_TRUE(signal.has_range()) << signal.name();
    }
  }
  // Overlaps would have been warnings, and the load has none; this states it for the multiplexed pages.
  EXPECT_TRUE(message(0x3F0).is_multiplexed());
}

TEST_F(VehicleDatabase, RangesCoverWhatAVehicleProduces) {
  ASSERT_TRUE(result_->ok());
  // Wheel speeds to 250 km/h and beyond, a steering wheel to +-900 deg, pressures to 250 bar.
  const auto check = [&](std::uint32_t id, const char* name, double value) {
    const Signal* signal = message(id).find_signal(name);
    ASSERT_NE(signal, nullptr) << name;
    std::uint64_t raw = 0;
    EXPECT_EQ(signal->physical_to_raw(value, raw), EncodeStatus::ok) << name << " = " << value;
  };
  check(0x200, "WheelSpeedFL", 300.0);
  check(0x200, "WheelSpeedRR", 0.0);
  check(0x100, "SteeringWheelAngleCommand", -900.0);
  check(0x220, "SteeringWheelAngle", 900.0);
  check(0x101, "MasterCylinderPressure", 250.0);
  check(0x120, "BrakePressureRequestRL", 250.0);
  check(0x210, "LateralAcceleration", -15.0);
  check(0x301, "PositionX", -1500000.123);
}

TEST_F(VehicleDatabase, WorkedExampleOfDocsDbcMdHolds) {
  ASSERT_TRUE(result_->ok());
  // docs/dbc.md: WheelSpeedFL = 100 km/h (Intel, 12|13) and PitchAngle = -1.5 deg (Motorola, 23|16).
  const Message& wheels = message(0x200);
  std::vector<std::optional<double>> values(wheels.signals().size());
  values[*wheels.signal_index("WheelSpeedFL")] = 100.0;
  Frame frame;
  ASSERT_TRUE(wheels.encode(values, frame));
  EXPECT_EQ(frame.data[1], 0x00);  // raw 2000 = 0x7D0: low nibble 0 in bits 12..15
  EXPECT_EQ(frame.data[2], 0x7D);
  EXPECT_EQ(frame.data[3], 0x00);
  const Message& attitude = message(0x300);
  std::vector<std::optional<double>> angles(attitude.signals().size());
  angles[*attitude.signal_index("PitchAngle")] = -1.5;
  ASSERT_TRUE(attitude.encode(angles, frame));
  EXPECT_EQ(frame.data[2], 0xFA);  // raw -1500 = 0xFA24, most significant byte first
  EXPECT_EQ(frame.data[3], 0x24);
}

TEST_F(VehicleDatabase, EnumerationsHaveValueTables) {
  ASSERT_TRUE(result_->ok());
  EXPECT_EQ(*message(0x101).find_signal("GearRequest")->value_descriptions().find(3), "D");
  EXPECT_EQ(*message(0x230).find_signal("DrivingDirection")->value_descriptions().find(2), "Reverse");
  EXPECT_EQ(*message(0x3F0).find_signal("EmulatorState")->value_descriptions().find(2), "Degraded");
  EXPECT_EQ(*message(0x3F0).find_signal("StatusPage")->value_descriptions().find(1), "ReceiveErrors");
}

}  // namespace
}  // namespace hilemu::dbc
