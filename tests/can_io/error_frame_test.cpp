// Error frames as SocketCAN drivers report them (linux/can/error.h layout), decoded without a kernel.

#include "can_io/error_frame.hpp"

#include <array>

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

namespace hilemu::can_io {
namespace {

ErrorFrame decode(std::uint32_t classes, std::array<std::uint8_t, 8> data) {
  return decode_error_frame(CAN_ERR_FLAG | classes, data);
}

TEST(ErrorFrame, BusOffWithCountersIsTheStateADriverReportsWhenItGivesUp) {
  const ErrorFrame error = decode(CAN_ERR_BUSOFF | CAN_ERR_CNT, {0, 0, 0, 0, 0, 0, 255, 3});
  EXPECT_TRUE(error.bus_off());
  EXPECT_EQ(error.state(), ControllerState::bus_off);
  EXPECT_EQ(error.transmit_error_counter(), 255);
  EXPECT_EQ(error.receive_error_counter(), 3);
  EXPECT_EQ(describe(error), "bus-off; error counters tx 255 rx 3");
}

TEST(ErrorFrame, ControllerStatusBitsNameTheFaultConfinementState) {
  EXPECT_EQ(decode(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE}).state(), ControllerState::error_passive);
  EXPECT_EQ(decode(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING}).state(), ControllerState::error_warning);
  EXPECT_EQ(decode(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_ACTIVE}).state(), ControllerState::error_active);
  EXPECT_EQ(decode(CAN_ERR_RESTARTED, {}).state(), ControllerState::error_active);
  EXPECT_EQ(decode(CAN_ERR_ACK, {}).state(), ControllerState::unknown);
  // Passive outranks warning when a driver reports both in one frame.
  EXPECT_EQ(decode(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_TX_PASSIVE}).state(),
            ControllerState::error_passive);
  EXPECT_EQ(describe(decode(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_PASSIVE})),
            "controller: rx buffer overflow, tx error passive");
}

TEST(ErrorFrame, ProtocolViolationNamesTypeLocationAndDirection) {
  const ErrorFrame error =
      decode(CAN_ERR_PROT | CAN_ERR_BUSERROR, {0, 0, CAN_ERR_PROT_STUFF | CAN_ERR_PROT_TX, CAN_ERR_PROT_LOC_ID28_21});
  EXPECT_TRUE(error.protocol_violation());
  EXPECT_EQ(describe(error),
            "protocol violation: bit stuffing error in ID bits 28-21 (standard: 10-3) (while transmitting); "
            "bus error");
}

TEST(ErrorFrame, LostArbitrationGivesTheBitWhenTheDriverKnowsIt) {
  EXPECT_EQ(describe(decode(CAN_ERR_LOSTARB, {12})), "lost arbitration at bit 12");
  EXPECT_EQ(describe(decode(CAN_ERR_LOSTARB, {CAN_ERR_LOSTARB_UNSPEC})), "lost arbitration");
}

TEST(ErrorFrame, TransceiverFaultsNameTheWireAndTheShort) {
  EXPECT_EQ(describe(decode(CAN_ERR_TRX, {0, 0, 0, 0, CAN_ERR_TRX_CANH_SHORT_TO_GND})),
            "transceiver: CANH short to ground");
  EXPECT_EQ(describe(decode(CAN_ERR_TRX, {0, 0, 0, 0, CAN_ERR_TRX_CANL_NO_WIRE | CAN_ERR_TRX_CANH_NO_WIRE})),
            "transceiver: CANH no wire, CANL no wire");
  EXPECT_EQ(describe(decode(CAN_ERR_TRX, {0, 0, 0, 0, CAN_ERR_TRX_CANL_SHORT_TO_CANH})),
            "transceiver: CANL short to CANH");
}

TEST(ErrorFrame, UnknownBitsAreShownNotSwallowed) {
  // A newer kernel may add classes or status bits; the description must still show they were set.
  EXPECT_EQ(describe(decode(0x10000000, {})), "unknown error classes 0x10000000");
  EXPECT_EQ(describe(decode(CAN_ERR_CRTL, {0, 0x80})), "controller: unknown bits 0x80");
  EXPECT_EQ(describe(decode(0, {})), "error frame without error class");
}

TEST(ErrorFrame, ShortPayloadIsZeroPaddedAndFlagsAreMasked) {
  const std::array<std::uint8_t, 2> payload{7, CAN_ERR_CRTL_TX_WARNING};
  const ErrorFrame error = decode_error_frame(CAN_ERR_FLAG | CAN_EFF_FLAG | CAN_ERR_CRTL, payload);
  EXPECT_EQ(error.classes, CAN_ERR_CRTL);
  EXPECT_EQ(error.data[1], CAN_ERR_CRTL_TX_WARNING);
  EXPECT_EQ(error.data[7], 0);
}

}  // namespace
}  // namespace hilemu::can_io
