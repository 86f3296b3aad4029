#include "can_io/error_frame.hpp"

#include <algorithm>
#include <string_view>

#include <fmt/format.h>
#include <linux/can.h>
#include <linux/can/error.h>

namespace hilemu::can_io {
namespace {

struct BitName {
  std::uint8_t bit;
  std::string_view name;
};

constexpr BitName controller_bits[] = {
    {CAN_ERR_CRTL_RX_OVERFLOW, "rx buffer overflow"}, {CAN_ERR_CRTL_TX_OVERFLOW, "tx buffer overflow"},
    {CAN_ERR_CRTL_RX_WARNING, "rx error warning"},    {CAN_ERR_CRTL_TX_WARNING, "tx error warning"},
    {CAN_ERR_CRTL_RX_PASSIVE, "rx error passive"},    {CAN_ERR_CRTL_TX_PASSIVE, "tx error passive"},
    {CAN_ERR_CRTL_ACTIVE, "back to error active"},
};

constexpr BitName protocol_type_bits[] = {
    {CAN_ERR_PROT_BIT, "single bit error"},
    {CAN_ERR_PROT_FORM, "frame format error"},
    {CAN_ERR_PROT_STUFF, "bit stuffing error"},
    {CAN_ERR_PROT_BIT0, "unable to send dominant bit"},
    {CAN_ERR_PROT_BIT1, "unable to send recessive bit"},
    {CAN_ERR_PROT_OVERLOAD, "bus overload"},
    {CAN_ERR_PROT_ACTIVE, "active error announcement"},
};

std::string_view protocol_location(std::uint8_t location) {
  switch (location) {
    case CAN_ERR_PROT_LOC_SOF:
      return "start of frame";
    case CAN_ERR_PROT_LOC_ID28_21:
      return "ID bits 28-21 (standard: 10-3)";
    case CAN_ERR_PROT_LOC_ID20_18:
      return "ID bits 20-18 (standard: 2-0)";
    case CAN_ERR_PROT_LOC_SRTR:
      return "substitute RTR (standard: RTR)";
    case CAN_ERR_PROT_LOC_IDE:
      return "identifier extension";
    case CAN_ERR_PROT_LOC_ID17_13:
      return "ID bits 17-13";
    case CAN_ERR_PROT_LOC_ID12_05:
      return "ID bits 12-5";
    case CAN_ERR_PROT_LOC_ID04_00:
      return "ID bits 4-0";
    case CAN_ERR_PROT_LOC_RTR:
      return "RTR";
    case CAN_ERR_PROT_LOC_RES1:
      return "reserved bit 1";
    case CAN_ERR_PROT_LOC_RES0:
      return "reserved bit 0";
    case CAN_ERR_PROT_LOC_DLC:
      return "data length code";
    case CAN_ERR_PROT_LOC_DATA:
      return "data section";
    case CAN_ERR_PROT_LOC_CRC_SEQ:
      return "CRC sequence";
    case CAN_ERR_PROT_LOC_CRC_DEL:
      return "CRC delimiter";
    case CAN_ERR_PROT_LOC_ACK:
      return "ACK slot";
    case CAN_ERR_PROT_LOC_ACK_DEL:
      return "ACK delimiter";
    case CAN_ERR_PROT_LOC_EOF:
      return "end of frame";
    case CAN_ERR_PROT_LOC_INTERM:
      return "intermission";
    default:
      return {};
  }
}

std::string_view wire_status(std::uint8_t status) {
  switch (status) {
    case 0x4:
      return "no wire";
    case 0x5:
      return "short to battery";
    case 0x6:
      return "short to VCC";
    case 0x7:
      return "short to ground";
    case 0x8:
      return "short to CANH";
    default:
      return {};
  }
}

// Appends "a, b, c" for the set bits, "unspecified" for none, and the hex value of unknown bits.
void append_bits(std::string& text, std::uint8_t value, std::span<const BitName> names) {
  std::uint8_t known = 0;
  bool first = true;
  for (const BitName& entry : names) {
    known = static_cast<std::uint8_t>(known | entry.bit);
    if ((value & entry.bit) == 0) continue;
    if (!first) text += ", ";
    text += entry.name;
    first = false;
  }
  const auto unknown = static_cast<std::uint8_t>(value & ~known);
  if (unknown != 0) {
    if (!first) text += ", ";
    text += fmt::format("unknown bits 0x{:02x}", unknown);
    first = false;
  }
  if (first) text += "unspecified";
}

}  // namespace

const char* to_string(ControllerState state) {
  switch (state) {
    case ControllerState::unknown:
      return "unknown";
    case ControllerState::error_active:
      return "error active";
    case ControllerState::error_warning:
      return "error warning";
    case ControllerState::error_passive:
      return "error passive";
    case ControllerState::bus_off:
      return "bus-off";
  }
  return "unknown";
}

bool ErrorFrame::transmit_timeout() const { return (classes & CAN_ERR_TX_TIMEOUT) != 0; }
bool ErrorFrame::lost_arbitration() const { return (classes & CAN_ERR_LOSTARB) != 0; }
bool ErrorFrame::controller_problem() const { return (classes & CAN_ERR_CRTL) != 0; }
bool ErrorFrame::protocol_violation() const { return (classes & CAN_ERR_PROT) != 0; }
bool ErrorFrame::transceiver_problem() const { return (classes & CAN_ERR_TRX) != 0; }
bool ErrorFrame::no_acknowledgement() const { return (classes & CAN_ERR_ACK) != 0; }
bool ErrorFrame::bus_off() const { return (classes & CAN_ERR_BUSOFF) != 0; }
bool ErrorFrame::bus_error() const { return (classes & CAN_ERR_BUSERROR) != 0; }
bool ErrorFrame::restarted() const { return (classes & CAN_ERR_RESTARTED) != 0; }
bool ErrorFrame::has_error_counters() const { return (classes & CAN_ERR_CNT) != 0; }

ControllerState ErrorFrame::state() const {
  if (bus_off()) return ControllerState::bus_off;
  if (controller_problem()) {
    const std::uint8_t status = data[1];
    if (status & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) return ControllerState::error_passive;
    if (status & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) return ControllerState::error_warning;
    if (status & CAN_ERR_CRTL_ACTIVE) return ControllerState::error_active;
  }
  if (restarted()) return ControllerState::error_active;
  return ControllerState::unknown;
}

ErrorFrame decode_error_frame(std::uint32_t identifier, std::span<const std::uint8_t> payload) {
  ErrorFrame error;
  error.classes = identifier & CAN_ERR_MASK;
  std::copy_n(payload.begin(), std::min(payload.size(), error.data.size()), error.data.begin());
  return error;
}

std::string describe(const ErrorFrame& error) {
  std::string text;
  auto next = [&text] {
    if (!text.empty()) text += "; ";
  };
  if (error.bus_off()) {
    next();
    text += "bus-off";
  }
  if (error.restarted()) {
    next();
    text += "controller restarted";
  }
  if (error.transmit_timeout()) {
    next();
    text += "transmit timeout";
  }
  if (error.lost_arbitration()) {
    next();
    text += error.lost_arbitration_bit() == 0 ? std::string("lost arbitration")
                                              : fmt::format("lost arbitration at bit {}", error.lost_arbitration_bit());
  }
  if (error.controller_problem()) {
    next();
    text += "controller: ";
    append_bits(text, error.data[1], controller_bits);
  }
  if (error.protocol_violation()) {
    next();
    text += "protocol violation: ";
    append_bits(text, static_cast<std::uint8_t>(error.data[2] & ~CAN_ERR_PROT_TX), protocol_type_bits);
    const std::string_view location = protocol_location(error.data[3]);
    if (!location.empty()) {
      text += " in ";
      text += location;
    } else if (error.data[3] != CAN_ERR_PROT_LOC_UNSPEC) {
      text += fmt::format(" at unknown location 0x{:02x}", error.data[3]);
    }
    if (error.data[2] & CAN_ERR_PROT_TX) text += " (while transmitting)";
  }
  if (error.transceiver_problem()) {
    next();
    text += "transceiver: ";
    const std::uint8_t status = error.data[4];
    const std::string_view high = wire_status(status & 0x0F);
    const std::string_view low = wire_status(static_cast<std::uint8_t>(status >> 4));
    if (!high.empty()) text += fmt::format("CANH {}", high);
    if (!low.empty()) text += fmt::format("{}CANL {}", high.empty() ? "" : ", ", low);
    if (high.empty() && low.empty()) {
      text +=
          status == CAN_ERR_TRX_UNSPEC ? std::string("unspecified") : fmt::format("unknown status 0x{:02x}", status);
    }
  }
  if (error.no_acknowledgement()) {
    next();
    text += "no acknowledgement on transmission";
  }
  if (error.bus_error()) {
    next();
    text += "bus error";
  }
  if (error.has_error_counters()) {
    next();
    text += fmt::format("error counters tx {} rx {}", error.transmit_error_counter(), error.receive_error_counter());
  }
  constexpr std::uint32_t known_classes = CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_CRTL | CAN_ERR_PROT |
                                          CAN_ERR_TRX | CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR |
                                          CAN_ERR_RESTARTED | CAN_ERR_CNT;
  if (const std::uint32_t unknown = error.classes & ~known_classes; unknown != 0) {
    next();
    text += fmt::format("unknown error classes 0x{:x}", unknown);
  }
  if (text.empty()) text = "error frame without error class";
  return text;
}

}  // namespace hilemu::can_io
