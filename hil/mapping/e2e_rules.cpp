#include "hil/mapping/e2e_rules.hpp"

#include <cmath>

#include <fmt/format.h>

#include "hil/mapping/database_names.hpp"
#include "hil/mapping/table_fields.hpp"

namespace hilemu::hil::mapping {
namespace {

// A longer run only delays an input after each timeout (by resync_frames - 1 cycles): 15 frames of a
// 4-bit counter are already a whole turn of it.
constexpr double max_resync_frames = 15;

}  // namespace

void resolve_e2e(Diagnostics& diagnostics, const toml::table& table, const dbc::Message& message,
                 const std::string& context, bool received, E2eRules& rules, std::vector<std::uint32_t>& reserved) {
  if (const toml::node* node = table.get("counter")) {
    std::string name;
    std::optional<double> max_delta;
    std::uint32_t resync_frames = 1;
    const toml::table* counter_table = node->as_table();
    if (const auto* text = node->as_string()) {
      name = text->get();
      // Read as "no counter", an empty name would turn the check off without a word.
      if (name.empty())
        diagnostics.error(node->source(), context, "counter = \"\" names no signal (to check none, leave counter out)");
    } else if (counter_table != nullptr) {
      check_keys(diagnostics, *counter_table, {"signal", "max_delta", "resync_frames"}, context + " counter");
      name = read_string(diagnostics, *counter_table, "signal", context + " counter").value_or("");
      if (name.empty()) diagnostics.error(node->source(), context, "counter needs 'signal'");
      max_delta = read_number(diagnostics, *counter_table, "max_delta", context + " counter");
      const auto resync = read_number(diagnostics, *counter_table, "resync_frames", context + " counter");
      if (resync && !received) {
        diagnostics.error(counter_table->get("resync_frames")->source(), context + " counter",
                          "resync_frames is for received messages (inputs); the emulator's own counter needs none");
      } else if (resync && (*resync < 1.0 || *resync > max_resync_frames || *resync != std::floor(*resync))) {
        diagnostics.error(counter_table->get("resync_frames")->source(), context + " counter",
                          fmt::format("resync_frames = {} must be an integer from 1 (the first frame after a start or "
                                      "a timeout is taken) to {}",
                                      *resync, max_resync_frames));
      } else if (resync) {
        resync_frames = static_cast<std::uint32_t>(*resync);
      }
    } else {
      diagnostics.error(node->source(), context,
                        "counter must be a signal name or a table { signal = ..., max_delta = ... }");
    }
    if (!name.empty()) {
      if (const auto index = find_signal(diagnostics, message, name, node->source(), context + " counter")) {
        const dbc::Signal& signal = message.signals()[*index];
        if (signal.value_type() != dbc::ValueType::integer || signal.is_signed() || signal.length() > 16 ||
            signal.is_multiplexed()) {
          diagnostics.error(
              node->source(), context,
              fmt::format("counter signal '{}' must be an unsigned integer of at most 16 bits outside any multiplexing",
                          name));
        } else {
          CounterRule rule;
          rule.signal_index = *index;
          rule.modulus = 1U << signal.length();
          if (max_delta) {
            if (*max_delta < 1.0 || *max_delta >= rule.modulus || *max_delta != std::floor(*max_delta)) {
              diagnostics.error(node->source(), context,
                                fmt::format("counter max_delta must be an integer from 1 to {}", rule.modulus - 1));
            } else {
              rule.max_delta = static_cast<std::uint32_t>(*max_delta);
            }
          }
          rule.resync_frames = resync_frames;
          rules.counter = rule;
          reserved.push_back(*index);
        }
      }
    }
  }
  if (const toml::node* node = table.get("crc")) {
    const toml::table* crc_table = node->as_table();
    if (crc_table == nullptr) {
      diagnostics.error(
          node->source(), context,
          "crc must be a table { signal = ..., algorithm = \"crc8_h2f\" | \"crc8_sae_j1850\", data_id = ... }");
      return;
    }
    const std::string crc_context = context + " crc";
    check_keys(diagnostics, *crc_table, {"signal", "algorithm", "data_id", "data_id_mode"}, crc_context);
    const auto name = read_string(diagnostics, *crc_table, "signal", crc_context);
    const auto algorithm_name = read_string(diagnostics, *crc_table, "algorithm", crc_context);
    if (!name) diagnostics.error(node->source(), context, "crc needs 'signal'");
    if (!algorithm_name)
      diagnostics.error(node->source(), context, "crc needs 'algorithm' (\"crc8_h2f\" or \"crc8_sae_j1850\")");
    if (!name || !algorithm_name) return;
    CrcRule rule;
    const auto algorithm = parse_crc_algorithm(*algorithm_name);
    if (!algorithm) {
      diagnostics.error(
          crc_table->get("algorithm")->source(), crc_context,
          fmt::format("unknown algorithm '{}'{}; expected 'crc8_h2f' or 'crc8_sae_j1850'", *algorithm_name,
                      did_you_mean(*algorithm_name, std::vector<std::string>{"crc8_h2f", "crc8_sae_j1850"})));
      return;
    }
    rule.algorithm = *algorithm;
    const auto data_id = read_number(diagnostics, *crc_table, "data_id", crc_context);
    if (data_id) {
      if (*data_id < 0 || *data_id > 0xFFFF || *data_id != std::floor(*data_id)) {
        diagnostics.error(crc_table->get("data_id")->source(), crc_context,
                          "data_id must be an integer from 0 to 0xFFFF");
      }
      rule.data_id = static_cast<std::uint16_t>(*data_id);
      rule.data_id_mode = DataIdMode::both;
    }
    if (const auto mode_name = read_string(diagnostics, *crc_table, "data_id_mode", crc_context)) {
      const auto mode = parse_data_id_mode(*mode_name);
      if (!mode) {
        diagnostics.error(crc_table->get("data_id_mode")->source(), crc_context,
                          fmt::format("unknown data_id_mode '{}'{}; expected 'both', 'low' or 'none'", *mode_name,
                                      did_you_mean(*mode_name, std::vector<std::string>{"both", "low", "none"})));
      } else {
        rule.data_id_mode = *mode;
        if (*mode != DataIdMode::none && !data_id)
          diagnostics.error(node->source(), crc_context, "data_id_mode needs a data_id");
      }
    }
    const auto index = find_signal(diagnostics, message, *name, crc_table->get("signal")->source(), crc_context);
    if (!index) return;
    const dbc::Signal& signal = message.signals()[*index];
    const bool aligned = signal.byte_order() == dbc::ByteOrder::little_endian ? signal.start_bit() % 8 == 0
                                                                              : signal.start_bit() % 8 == 7;
    if (signal.length() != 8 || !aligned || signal.is_multiplexed() || signal.value_type() != dbc::ValueType::integer) {
      diagnostics.error(crc_table->get("signal")->source(), crc_context,
                        fmt::format("CRC signal '{}' must be 8 bits filling one payload byte, outside any multiplexing "
                                    "(it is {} bits from bit {})",
                                    *name, signal.length(), signal.start_bit()));
      return;
    }
    rule.crc_byte = signal.start_bit() / 8;
    rules.crc = rule;
    rules.crc_signal_index = *index;
    reserved.push_back(*index);
  }
}

}  // namespace hilemu::hil::mapping
