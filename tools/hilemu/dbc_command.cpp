// hilemu dbc: the cantools-style front door to DBC databases.
//   hilemu dbc info FILE                       messages and signals as tables
//   hilemu dbc decode FILE [LOG]               candump output (file or stdin) with decoded signals
//   hilemu dbc encode FILE MESSAGE sig=value   one frame as ID#DATA, ready for cansend
//                     [--mapping M --counter N]   with the alive counter and CRC a receiver checks

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "can/candump_format.hpp"
#include "can/candump_log.hpp"
#include "can/frame_log_formats.hpp"
#include "can_io/error_frame.hpp"
#include "common/error.hpp"
#include "dbc/name_suggestion.hpp"
#include "dbc/parser.hpp"
#include "dbc/text_encoding.hpp"
#include "tools/hilemu/commands.hpp"
#include "hil/mapping_file.hpp"

namespace hilemu::hil {

namespace {

// Every refusal of this command is a usage or input error (README "Exit status"); the messages are
// printed where the problem is found, since a decode goes on past bad lines.
constexpr int input_error = exit_code(ExitStatus::usage_or_input_error);

using namespace hilemu::dbc;

struct DbcOptions {
  std::string file;
  bool strict = false;
  bool quiet = false;
  // decode
  std::string log;
  bool single_line = false;
  bool json = false;  // decode and encode: one JSON object per frame (JSON Lines)
  // encode
  std::string message;
  std::vector<std::string> assignments;
  bool no_range_check = false;
  bool fill_ones = false;
  std::string mapping;  // end-to-end protection (counter, CRC) from this signal mapping
  std::optional<std::uint64_t> counter;
};

// Loads the database and reports its diagnostics on stderr; nullopt when it cannot be used.
std::optional<Database> load(const DbcOptions& options) {
  LoadOptions load_options;
  load_options.warnings_as_errors = options.strict;
  LoadResult result = load_file(options.file, load_options);
  for (const Diagnostic& diagnostic : result.diagnostics) {
    if (options.quiet && diagnostic.severity == Severity::warning) continue;
    std::cerr << to_utf8(to_string(diagnostic)) << '\n';
  }
  if (!result.ok()) {
    std::cerr << "hilemu dbc: " << options.file << ": " << result.error_count() << " error(s), database not loaded\n";
    return std::nullopt;
  }
  return std::move(result.database);
}

std::string id_text(const Message& message) {
  if (!message.has_frame_id()) return fmt::format("(BO_ {})", message.dbc_id());
  return message.is_extended() ? fmt::format("0x{:08X}", message.id()) : fmt::format("0x{:03X}", message.id());
}

std::string number(double value) { return fmt::format("{}", value); }

// Terminal columns of UTF-8 text (code points; the units and names in DBC files are not wide).
std::size_t display_width(std::string_view text) {
  return static_cast<std::size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string pad(const std::string& text, std::size_t width, bool right) {
  const std::string fill(width > display_width(text) ? width - display_width(text) : 0, ' ');
  return right ? fill + text : text + fill;
}

// Decimals a signal's resolution needs (0.1 -> 1, 0.05 -> 2, 0.25 -> 2, 1 -> 0, 3.6622e-09 -> 13), so
// that decoded values print as 12.3 and not as 12.300000000000001, and a fine factor keeps all its
// digits. The search runs to the 17 significant digits a double holds (for factors and offsets above
// 1e-12 it ends at 12 decimals, as it always did).
int decimals_for(const Signal& signal) {
  int decimals = 0;
  for (const double value : {signal.factor(), signal.offset()}) {
    const double magnitude = std::fabs(value);
    const int leading = magnitude > 0 ? static_cast<int>(std::floor(std::log10(magnitude))) : 0;
    const int limit = std::clamp(16 - leading, 12, 340);
    for (int d = 0; d <= limit; ++d) {
      const double scaled = magnitude * std::pow(10.0, d);
      if (std::fabs(scaled - std::round(scaled)) <= 1e-9 * std::max(1.0, scaled)) {
        decimals = std::max(decimals, d);
        break;
      }
      if (d == limit) decimals = std::max(decimals, limit);
    }
  }
  return decimals;
}

// Decimals for one value: those of the resolution, but beyond the 12 of ordinary factors no more
// than the 15 significant digits the double computation raw * factor + offset keeps.
int decimals_for(const Signal& signal, double physical) {
  const int decimals = decimals_for(signal);
  if (decimals <= 12) return decimals;
  const int leading = physical == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(std::fabs(physical))));
  return std::clamp(14 - leading, 12, decimals);
}

// Factor 1 and offset 0: the physical value is the raw integer, exact in all 64 bits (a double
// holds 53).
bool is_exact_integer(const Signal& signal) {
  return signal.value_type() == ValueType::integer && signal.factor() == 1.0 && signal.offset() == 0.0;
}

std::string integer_text(const Signal& signal, std::uint64_t raw) {
  return signal.is_signed() ? std::to_string(signal.raw_to_integer(raw)) : std::to_string(raw);
}

std::string format_value(const Signal& signal, double physical, std::uint64_t raw) {
  if (signal.value_type() == ValueType::integer) {
    if (const std::string* name = signal.value_descriptions().find(signal.raw_to_integer(raw))) {
      return "'" + to_utf8(*name) + "'";
    }
  }
  std::string text;
  if (is_exact_integer(signal)) {
    text = integer_text(signal, raw);
  } else if (signal.value_type() != ValueType::integer || !std::isfinite(physical)) {
    text = number(physical);
  } else {
    text = fmt::format("{:.{}f}", physical, decimals_for(signal, physical));
    if (text.front() == '-' && text.find_first_not_of("0.", 1) == std::string::npos) text.erase(0, 1);  // no "-0.0"
  }
  if (!signal.unit().empty()) text += " " + to_utf8(signal.unit());
  return text;
}

// A decoded value for JSON: factor-1 integers as exact integer numbers (nlohmann keeps all 64 bits),
// others as the number the text output shows (so 12.3 and not 12.300000000000001), non-finite
// floats as "nan", "inf", "-inf" (JSON has no such numbers).
nlohmann::ordered_json json_value(const Signal& signal, double physical, std::uint64_t raw) {
  if (is_exact_integer(signal)) {
    if (signal.is_signed()) return signal.raw_to_integer(raw);
    return raw;
  }
  if (std::isnan(physical)) return "nan";
  if (std::isinf(physical)) return physical > 0 ? "inf" : "-inf";
  if (signal.value_type() != ValueType::integer) return physical;
  const std::string text = fmt::format("{:.{}f}", physical, decimals_for(signal, physical));
  return std::strtod(text.c_str(), nullptr) + 0.0;  // + 0.0: no -0.0
}

// The decoded content of one frame: message, signals (by name, in the DBC's order), value-table
// labels, and the signals a short frame does not hold.
nlohmann::ordered_json decoded_json(const Message& message, const Frame& frame, DecodeStatus status,
                                    std::span<const double> values, std::span<const SignalState> states) {
  nlohmann::ordered_json json;
  json["message"] = to_utf8(message.name());
  if (status == DecodeStatus::remote_frame) {
    json["remote_request"] = true;
    return json;
  }
  nlohmann::ordered_json signals = nlohmann::ordered_json::object();
  nlohmann::ordered_json labels = nlohmann::ordered_json::object();
  nlohmann::ordered_json missing = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < message.signals().size(); ++i) {
    const Signal& signal = message.signals()[i];
    if (states[i] == SignalState::missing) missing.push_back(to_utf8(signal.name()));
    if (states[i] != SignalState::valid) continue;
    const std::uint64_t raw = signal.extract_raw(frame);
    signals[to_utf8(signal.name())] = json_value(signal, values[i], raw);
    if (signal.value_type() == ValueType::integer) {
      if (const std::string* name = signal.value_descriptions().find(signal.raw_to_integer(raw))) {
        labels[to_utf8(signal.name())] = to_utf8(*name);
      }
    }
  }
  json["signals"] = std::move(signals);
  if (!labels.empty()) json["labels"] = std::move(labels);
  if (!missing.empty()) json["missing"] = std::move(missing);
  return json;
}

std::string multiplex_text(const Message& message, const Signal& signal) {
  std::string text;
  if (signal.is_multiplexed()) {
    text = "m";
    const auto values = signal.multiplexer_values();
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i != 0) text += ",";
      text += values[i].first == values[i].last ? std::to_string(values[i].first)
                                                : fmt::format("{}-{}", values[i].first, values[i].last);
    }
    if (values.size() != 1 || signal.is_multiplexer()) {
      text += "(" + message.signals()[*signal.multiplexer_index()].name() + ")";
    }
  }
  if (signal.is_multiplexer()) text += "M";
  return text;
}

// --- info -----------------------------------------------------------------------------------------

int run_info(const DbcOptions& options) {
  const auto database = load(options);
  if (!database) return input_error;
  std::size_t signal_count = 0;
  for (const Message& message : database->messages()) signal_count += message.signals().size();
  fmt::print("{}\n", options.file);
  if (!database->version().empty()) fmt::print("  version   {}\n", to_utf8(database->version()));
  if (!database->bus_type().empty()) fmt::print("  bus type  {}\n", to_utf8(database->bus_type()));
  std::string nodes;
  for (const Node& node : database->nodes()) nodes += (nodes.empty() ? "" : " ") + node.name;
  fmt::print("  nodes     {}\n", nodes.empty() ? "-" : nodes);
  fmt::print("  {} messages, {} signals\n", database->messages().size(), signal_count);

  for (const Message& message : database->messages()) {
    std::string senders;
    for (const std::string& sender : message.senders()) senders += (senders.empty() ? "" : ",") + sender;
    std::string flags;
    if (message.is_fd()) flags += message.bitrate_switch() ? "  CAN FD (BRS)" : "  CAN FD";
    if (message.is_multiplexed()) flags += "  multiplexed";
    const std::string name = message.name() == message.short_name()
                                 ? message.name()
                                 : fmt::format("{} (BO_ {})", message.name(), message.short_name());
    fmt::print("\n{}  {}  dlc {}  cycle {}  {}  senders {}{}\n", id_text(message), name, message.length(),
               message.cycle_time() ? fmt::format("{} ms", message.cycle_time()->count()) : std::string("-"),
               message.send_type().empty() ? std::string("-") : to_utf8(message.send_type()),
               senders.empty() ? "-" : senders, flags);
    if (message.signals().empty()) continue;

    struct Row {
      std::string cells[10];
    };
    std::vector<Row> rows;
    rows.push_back({{"signal", "mux", "start", "len", "order", "type", "factor", "offset", "range", "unit"}});
    for (const Signal& signal : message.signals()) {
      const char* type = signal.value_type() == ValueType::ieee_float    ? "float"
                         : signal.value_type() == ValueType::ieee_double ? "double"
                         : signal.is_signed()                            ? "signed"
                                                                         : "unsigned";
      rows.push_back(
          {{signal.name(), multiplex_text(message, signal), std::to_string(signal.start_bit()),
            std::to_string(signal.length()), signal.byte_order() == ByteOrder::little_endian ? "Intel" : "Motorola",
            type, number(signal.factor()), number(signal.offset()),
            signal.has_range() ? fmt::format("[{}, {}]", number(signal.minimum()), number(signal.maximum()))
                               : std::string("-"),
            to_utf8(signal.unit())}});
    }
    std::size_t widths[10] = {};
    for (const Row& row : rows) {
      for (std::size_t c = 0; c < 10; ++c) widths[c] = std::max(widths[c], display_width(row.cells[c]));
    }
    for (const Row& row : rows) {
      std::string line = "  ";
      for (std::size_t c = 0; c < 10; ++c) {
        line += "  ";
        line += pad(row.cells[c], widths[c], c == 2 || c == 3);
      }
      while (!line.empty() && line.back() == ' ') line.pop_back();
      fmt::print("{}\n", line);
    }
  }
  return 0;
}

// --- decode ---------------------------------------------------------------------------------------

int run_decode(const DbcOptions& options) {
  const auto database = load(options);
  if (!database) return input_error;
  std::ifstream file;
  std::istream* input = &std::cin;
  const std::string source = options.log.empty() ? std::string("<stdin>") : options.log;
  if (!options.log.empty()) {
    file.open(options.log, std::ios::binary);
    if (!file) {
      std::cerr << "hilemu dbc decode: " << options.log << ": cannot open\n";
      return input_error;
    }
    input = &file;
  }
  std::unique_ptr<can::FrameLogReader> reader;
  try {
    can::FrameLogReadOptions read_options;
    read_options.lenient = true;  // every bad line is reported, passed through and counted
    reader = can::open_frame_log_reader(*input, source, std::move(read_options));
  } catch (const can::FrameLogError& error) {
    std::cerr << "hilemu dbc decode: " << error.what() << '\n';
    return 1;
  }
  std::vector<double> values(database->max_signal_count());
  std::vector<SignalState> states(database->max_signal_count());
  std::size_t bad_lines = 0;
  can::FrameLogRecord record;
  std::string out;
  try {
    while (reader->next(record)) {
      // A binary log's objects without a frame (line 0: no text to pass through) print nothing.
      if (record.kind == can::FrameLogRecordKind::other && record.location.line == 0) continue;
      // Text logs pass every line through as written; a binary log shows each frame as candump -l.
      if (!record.text.empty() || record.kind != can::FrameLogRecordKind::frame) {
        out = record.text;
      } else {
        out = can::format_candump_log_line(record.entry, record.entry.channel_name);
      }
      if (record.kind == can::FrameLogRecordKind::skipped) {
        ++bad_lines;
        // A line over the length limit was not kept: it cannot be passed through.
        const bool kept = !record.text.empty();
        std::cerr << can::format_location(source, record.location) << ": error: " << record.problem
                  << (kept && !options.json ? " (line passed through)\n" : " (left out)\n");
        if (!kept) continue;
      } else if (record.kind == can::FrameLogRecordKind::frame && record.entry.timed_frame.error_frame) {
        const Frame& frame = record.entry.timed_frame.frame;
        out += " :: error frame: " +
               can_io::describe(can_io::decode_error_frame(frame.id, std::span(frame.data.data(), frame.length)));
      } else if (record.kind == can::FrameLogRecordKind::frame) {
        const Frame& frame = record.entry.timed_frame.frame;
        if (const Message* message = database->find_message(frame)) {
          const DecodeResult result = message->decode(frame, values, states);
          out += " ::";
          if (result.status == DecodeStatus::remote_frame) {
            out += " " + message->name() + " (remote request)";
          } else {
            std::vector<std::string> fields;
            std::vector<std::string> missing;
            for (std::size_t i = 0; i < message->signals().size(); ++i) {
              const Signal& signal = message->signals()[i];
              if (states[i] == SignalState::missing) missing.push_back(signal.name());
              if (states[i] != SignalState::valid) continue;
              fields.push_back(signal.name() + ": " + format_value(signal, values[i], signal.extract_raw(frame)));
            }
            if (options.single_line) {
              out += " " + message->name() + "(";
              for (std::size_t i = 0; i < fields.size(); ++i) out += (i == 0 ? "" : ", ") + fields[i];
              out += ")";
            } else {
              out += "\n" + message->name() + "(\n";
              for (const std::string& field : fields) out += "    " + field + ",\n";
              out += ")";
            }
            if (result.status == DecodeStatus::short_frame) {
              std::string names;
              for (const std::string& name : missing) names += (names.empty() ? "" : ", ") + name;
              std::cerr << can::format_location(source, {.line = record.location.line}) << ": warning: frame "
                        << can::format_cansend_frame(frame) << " has " << int(frame.length) << " bytes, "
                        << message->name() << " has " << message->length()
                        << (missing.empty() ? "" : "; not decoded: " + names) << '\n';
              if (!missing.empty())
                out += options.single_line ? " [missing: " + names + "]" : "\n    [missing: " + names + "]";
            }
          }
        }
      }
      out += '\n';
      if (options.json) {
        if (record.kind != can::FrameLogRecordKind::frame) continue;
        const Frame& frame = record.entry.timed_frame.frame;
        nlohmann::ordered_json json;
        if (record.location.line != 0) json["line"] = record.location.line;
        if (record.entry.time_known) json["time_ns"] = record.entry.timed_frame.time.count();
        json["channel"] = record.entry.channel_name;
        json["frame"] = can::format_cansend_frame(frame);
        if (record.entry.timed_frame.error_frame) {
          json["error_frame"] =
              can_io::describe(can_io::decode_error_frame(frame.id, std::span(frame.data.data(), frame.length)));
        } else if (const Message* message = database->find_message(frame)) {
          const DecodeResult result = message->decode(frame, values, states);
          json.update(decoded_json(*message, frame, result.status, values, states));
        } else {
          json["message"] = nullptr;
        }
        std::cout << json.dump() << '\n' << std::flush;
        continue;
      }
      std::cout << out << std::flush;  // line by line, so that `candump | hilemu dbc decode` streams
    }
  } catch (const can::FrameLogError& error) {  // an input that cannot be read any further
    std::cerr << "hilemu dbc decode: " << error.what() << '\n';
    return 1;
  }
  if (bad_lines != 0) {
    std::cerr << "hilemu dbc decode: " << bad_lines << " line(s) could not be read as candump output\n";
    return input_error;
  }
  return 0;
}

// --- encode ---------------------------------------------------------------------------------------

std::optional<double> parse_number(std::string_view text) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  const auto [ptr, error] = std::from_chars(begin, end, value);
  if (error != std::errc{} || ptr != end || begin == end) return std::nullopt;
  return value;
}

// An integer as typed: decimal or 0x hex, with an optional sign; nullopt when it is not one.
struct TypedInteger {
  bool negative = false;
  std::uint64_t magnitude = 0;
  bool overflow = false;  // more than 64 bits of magnitude
};
std::optional<TypedInteger> parse_integer(std::string_view text) {
  TypedInteger result;
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
    result.negative = text.front() == '-';
    text.remove_prefix(1);
  }
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  if (hex) text.remove_prefix(2);
  if (text.empty() || text.front() == '+' || text.front() == '-') return std::nullopt;
  const auto [ptr, error] = std::from_chars(text.data(), text.data() + text.size(), result.magnitude, hex ? 16 : 10);
  if (ptr != text.data() + text.size() || (error != std::errc{} && error != std::errc::result_out_of_range)) {
    return std::nullopt;
  }
  result.overflow = error == std::errc::result_out_of_range;
  return result;
}

// The raw bits of an exact integer value for a factor-1 signal, or why it has none.
// The bits of a signed or unsigned raw value in the signal's length; nullopt when it does not fit.
std::optional<std::uint64_t> raw_bits_of(const Signal& signal, std::int64_t raw) {
  const std::uint32_t bits = signal.length();
  if (bits >= 64) return static_cast<std::uint64_t>(raw);
  const std::uint64_t mask = (std::uint64_t{1} << bits) - 1U;
  if (!signal.is_signed()) {
    if (raw < 0 || (static_cast<std::uint64_t>(raw) & ~mask) != 0) return std::nullopt;
    return static_cast<std::uint64_t>(raw);
  }
  const std::int64_t limit = std::int64_t{1} << (bits - 1);
  if (raw < -limit || raw >= limit) return std::nullopt;
  return static_cast<std::uint64_t>(raw) & mask;
}

std::optional<std::uint64_t> exact_raw(const Signal& signal, const TypedInteger& value, std::string_view typed,
                                       bool check_range, std::string& problem) {
  const std::uint32_t bits = signal.length();
  const std::uint64_t mask = bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1U;
  if (value.overflow) {
    problem = fmt::format("{} does not fit {} {} bits", typed, bits, signal.is_signed() ? "signed" : "unsigned");
    return std::nullopt;
  }
  const std::string text = (value.negative && value.magnitude != 0 ? "-" : "") + std::to_string(value.magnitude);
  // long double holds 64 mantissa bits here (x86-64): the comparisons with the DBC's range are exact.
  const long double exact =
      value.negative ? -static_cast<long double>(value.magnitude) : static_cast<long double>(value.magnitude);
  if (check_range && signal.has_range() && signal.minimum() <= signal.maximum() &&
      (exact < static_cast<long double>(signal.minimum()) || exact > static_cast<long double>(signal.maximum()))) {
    problem = fmt::format("{} is outside [{}, {}]{}", text, number(signal.minimum()), number(signal.maximum()),
                          signal.unit().empty() ? "" : " " + to_utf8(signal.unit()));
    return std::nullopt;
  }
  bool fits = false;
  std::uint64_t raw = 0;
  if (!signal.is_signed()) {
    fits = (!value.negative || value.magnitude == 0) && (value.magnitude & ~mask) == 0;
    raw = value.magnitude;
  } else {
    const std::uint64_t negative_limit = std::uint64_t{1} << (bits - 1);  // |lowest|
    fits = value.negative ? value.magnitude <= negative_limit : value.magnitude < negative_limit;
    raw = (value.negative ? 0U - value.magnitude : value.magnitude) & mask;
  }
  if (!fits) {
    problem = fmt::format("{} does not fit {} {} bits", text, bits, signal.is_signed() ? "signed" : "unsigned");
    return std::nullopt;
  }
  return raw;
}

// A double the codec accepts for the signal, next to the exact value (2^64 - 1 rounds to 2^64, which
// 64 bits cannot hold): it decides range and multiplexing in Message::encode; the exact raw value is
// written after.
double encodable_approximation(const Signal& signal, const TypedInteger& value) {
  double approximation = value.negative ? -static_cast<double>(value.magnitude) : static_cast<double>(value.magnitude);
  std::uint64_t unused = 0;
  for (int step = 0; step < 4 && signal.physical_to_raw(approximation, unused, false) != EncodeStatus::ok; ++step) {
    approximation = std::nextafter(approximation, 0.0);
  }
  return approximation;
}

std::string suggestion_text(const std::vector<std::string>& names) {
  if (names.empty()) return {};
  std::string text = "; did you mean ";
  for (std::size_t i = 0; i < names.size(); ++i) {
    text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + ("'" + names[i] + "'");
  }
  return text + "?";
}

const Message* find_message_argument(const Database& database, const std::string& argument) {
  if (const Message* message = database.find_message(argument)) return message;
  // Also accept the id: 0x100, 256, or 0x18DAF110 for an extended id.
  std::uint32_t id = 0;
  const bool hex = argument.size() > 2 && argument[0] == '0' && (argument[1] == 'x' || argument[1] == 'X');
  const char* begin = argument.data() + (hex ? 2 : 0);
  const auto [ptr, error] = std::from_chars(begin, argument.data() + argument.size(), id, hex ? 16 : 10);
  if (error != std::errc{} || ptr != argument.data() + argument.size()) return nullptr;
  if (const Message* message = database.find_message(id, false)) return message;
  return database.find_message(id, true);
}

// The counter and CRC rules of `message` in the mapping (as input or output); null when it has none.
const E2eRules* find_e2e_rules(const SignalMapping& mapping, const Message& message) {
  for (const InputMapping& input : mapping.inputs) {
    if (input.message == &message) return &input.e2e;
  }
  for (const OutputMapping& output : mapping.outputs) {
    if (output.message == &message) return &output.e2e;
  }
  return nullptr;
}

int run_encode(const DbcOptions& options) {
  const auto database = load(options);
  if (!database) return input_error;
  const Message* message = find_message_argument(*database, options.message);
  if (message == nullptr) {
    std::cerr << "hilemu dbc encode: no message '" << options.message << "' in " << options.file
              << suggestion_text(suggest_message_names(*database, options.message)) << '\n';
    return input_error;
  }
  if (message->name() != options.message && message->short_name() == options.message && !options.quiet) {
    std::cerr << "hilemu dbc encode: note: '" << options.message << "' is the short name of message '"
              << message->name() << "' (SystemMessageLongSymbol)\n";
  }
  if (!message->has_frame_id()) {
    std::cerr << "hilemu dbc encode: message " << message->name() << " has no CAN id a frame can carry\n";
    return input_error;
  }
  if (!message->is_fd() && message->length() > Frame::max_classic_length) {
    std::cerr << "hilemu dbc encode: message " << message->name() << " has " << message->length()
              << " bytes and is not CAN FD (its VFrameFormat): no single frame carries it\n";
    return input_error;
  }
  std::vector<std::optional<double>> values(message->signals().size());
  std::vector<std::pair<std::uint32_t, std::uint64_t>> exact_values;               // signal index, raw bits
  std::vector<std::optional<std::uint64_t>> named_raw(message->signals().size());  // value-table names
  for (const std::string& assignment : options.assignments) {
    const std::size_t equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0) {
      std::cerr << "hilemu dbc encode: '" << assignment << "' is not SIGNAL=VALUE\n";
      return input_error;
    }
    const std::string name = assignment.substr(0, equals);
    const std::string text = assignment.substr(equals + 1);
    const auto index = message->signal_index(name);
    if (!index) {
      std::cerr << "hilemu dbc encode: message " << message->name() << " has no signal '" << name << "'"
                << suggestion_text(suggest_signal_names(*message, name)) << '\n';
      return input_error;
    }
    if (values[*index]) {
      std::cerr << "hilemu dbc encode: signal " << name << " is given twice\n";
      return input_error;
    }
    const Signal& signal = message->signals()[*index];
    if (signal.name() != name && signal.short_name() == name && !options.quiet) {
      std::cerr << "hilemu dbc encode: note: '" << name << "' is the short name of signal '" << signal.name()
                << "' (SystemSignalLongSymbol)\n";
    }
    const auto integer = is_exact_integer(signal) ? parse_integer(text) : std::nullopt;
    if (integer) {
      std::string problem;
      const auto raw = exact_raw(signal, *integer, text, !options.no_range_check, problem);
      if (!raw) {
        std::cerr << "hilemu dbc encode: " << message->name() << "." << signal.name() << ": " << problem << '\n';
        return input_error;
      }
      exact_values.emplace_back(*index, *raw);
      values[*index] = encodable_approximation(signal, *integer);
    } else if (const auto value = parse_number(text)) {
      values[*index] = *value;
    } else if (const auto raw = signal.value_descriptions().find_value(text)) {
      // A value-table name is its raw value as the DBC gives it, in range or not (cantools does the
      // same): an "Init" or "SNA" outside [minimum, maximum] is common, and decode prints it by name.
      const std::optional<std::uint64_t> bits = raw_bits_of(signal, *raw);
      if (!bits) {
        std::cerr << "hilemu dbc encode: " << message->name() << "." << signal.name() << ": '" << text << "' is raw "
                  << *raw << ", which does not fit " << signal.length()
                  << (signal.is_signed() ? " signed" : " unsigned") << " bits\n";
        return input_error;
      }
      named_raw[*index] = bits;
      values[*index] = static_cast<double>(*raw) * signal.factor() + signal.offset();
    } else {
      std::string names;
      for (const ValueDescription& entry : signal.value_descriptions().entries()) {
        names += (names.empty() ? "" : ", ") + to_utf8(entry.description);
      }
      std::cerr << "hilemu dbc encode: value '" << text << "' for " << name << " is not a number"
                << (names.empty() ? std::string() : " nor one of " + names) << '\n';
      return input_error;
    }
  }
  std::optional<SignalMapping> mapping;
  const E2eRules* e2e = nullptr;
  if (!options.mapping.empty()) {
    MappingLoadResult loaded = load_mapping(options.mapping, *database);
    for (const std::string& error : loaded.errors) std::cerr << error << '\n';
    if (!options.quiet) {
      for (const std::string& warning : loaded.warnings) std::cerr << warning << '\n';
    }
    if (!loaded.ok()) {
      std::cerr << "hilemu dbc encode: " << options.mapping << ": mapping not loaded\n";
      return input_error;
    }
    mapping = std::move(loaded.mapping);
    e2e = find_e2e_rules(*mapping, *message);
    if (e2e == nullptr || (!e2e->counter && !e2e->crc)) {
      std::cerr << "hilemu dbc encode: " << options.mapping << " protects " << message->name()
                << " with neither an alive counter nor a CRC; the frame is sent as encoded\n";
      e2e = nullptr;
    }
  } else if (options.counter) {
    std::cerr << "hilemu dbc encode: --counter needs --mapping (the mapping names the counter signal)\n";
    return input_error;
  }
  if (e2e != nullptr && e2e->counter) {
    std::optional<double>& counter = values[e2e->counter->signal_index];
    if (counter && options.counter) {
      std::cerr << "hilemu dbc encode: the counter is given twice (--counter and "
                << message->signals()[e2e->counter->signal_index].name() << "=)\n";
      return input_error;
    }
    if (!counter) {
      if (options.counter.value_or(0) >= e2e->counter->modulus) {
        std::cerr << "hilemu dbc encode: --counter " << *options.counter << " does not fit "
                  << message->signals()[e2e->counter->signal_index].name() << " (0.." << e2e->counter->modulus - 1
                  << ")\n";
        return input_error;
      }
      const Signal& signal = message->signals()[e2e->counter->signal_index];
      counter = static_cast<double>(options.counter.value_or(0)) * signal.factor() + signal.offset();
    }
  }
  EncodeOptions encode_options;
  encode_options.check_range = !options.no_range_check;
  encode_options.fill_byte = options.fill_ones ? 0xFF : 0x00;
  encode_options.raw_values = named_raw;
  Frame frame;
  const EncodeResult result = message->encode(values, frame, encode_options);
  if (!result) {
    const Signal& signal = message->signals()[result.signal_index];
    std::string detail;
    const double value = values[result.signal_index].value_or(0.0);
    switch (result.status) {
      case EncodeStatus::out_of_range:
        detail = fmt::format("{} is outside [{}, {}]{}", number(value), number(signal.minimum()),
                             number(signal.maximum()), signal.unit().empty() ? "" : " " + to_utf8(signal.unit()));
        break;
      case EncodeStatus::not_representable:
        detail =
            fmt::format("{} does not fit {} {} bits with factor {} and offset {}", number(value), signal.length(),
                        signal.is_signed() ? "signed" : "unsigned", number(signal.factor()), number(signal.offset()));
        break;
      case EncodeStatus::inactive_signal: {
        const Signal& multiplexer = message->signals()[*signal.multiplexer_index()];
        detail = "it is not selected by the multiplexer value of " + multiplexer.name() + " (set " +
                 multiplexer.name() + "=" + multiplex_text(*message, signal).substr(1) + ")";
        break;
      }
      default:
        detail = std::string(to_string(result.status));
    }
    std::cerr << "hilemu dbc encode: " << message->name() << "." << signal.name() << ": " << detail << '\n';
    return input_error;
  }
  for (const auto& [index, raw] : exact_values) message->signals()[index].insert_raw(raw, frame);
  if (e2e != nullptr && e2e->crc) {
    message->signals()[e2e->crc_signal_index].insert_raw(protected_crc(*e2e->crc, frame.payload()), frame);
  }
  if (options.json) {
    // What the frame holds, read back: the values as the receiver will see them.
    std::vector<double> decoded(message->signals().size());
    std::vector<SignalState> states(message->signals().size());
    const DecodeResult read_back = message->decode(frame, decoded, states);
    nlohmann::ordered_json json;
    json["frame"] = can::format_cansend_frame(frame);
    json.update(decoded_json(*message, frame, read_back.status, decoded, states));
    std::cout << json.dump() << '\n';
    return 0;
  }
  std::cout << can::format_cansend_frame(frame) << '\n';
  return 0;
}

}  // namespace

void add_dbc_command(CLI::App& app) {
  auto options = std::make_shared<DbcOptions>();
  auto* dbc = app.add_subcommand("dbc", "Inspect DBC databases, decode candump output, encode frames for cansend");
  dbc->require_subcommand(1);
  const auto common = [&](CLI::App* command) {
    command->add_option("FILE", options->file, "DBC database")->required();
    command->add_flag("--strict", options->strict, "Treat DBC warnings as errors");
    command->add_flag("-q,--quiet", options->quiet, "Do not print DBC warnings");
  };

  auto* info = dbc->add_subcommand("info", "Print the messages and signals of a database");
  common(info);
  info->callback([options] { command_exit_status() = run_info(*options); });

  auto* decode = dbc->add_subcommand(
      "decode", "Decode candump output (candump -l log lines or candump's listing), from LOG or stdin");
  common(decode);
  decode->add_option("LOG", options->log, "candump output file (default: standard input)");
  decode->add_flag("-s,--single-line", options->single_line, "Print each decoded frame on one line");
  decode->add_flag("--json", options->json,
                   "Print one JSON object per frame instead (JSON Lines; 64-bit integers exact)");
  decode->callback([options] { command_exit_status() = run_decode(*options); });

  auto* encode = dbc->add_subcommand("encode", "Encode one frame and print it as ID#DATA for cansend");
  common(encode);
  encode->add_option("MESSAGE", options->message, "Message name (or id, e.g. 0x100)")->required();
  encode->add_option("SIGNALS", options->assignments,
                     "SIGNAL=VALUE pairs (physical values or value-table names); others take their start value");
  encode->add_flag("--no-range-check", options->no_range_check, "Accept values outside [minimum, maximum]");
  encode->add_flag("--fill-ones", options->fill_ones, "Set unused bits to 1 instead of 0");
  encode->add_flag("--json", options->json, "Print the frame and the values it holds as one JSON object");
  encode->add_option(
      "--mapping", options->mapping,
      "Signal mapping (e.g. dbc/hilemu_vehicle.mapping.toml): fill in the message's alive counter and CRC "
      "as its receiver checks them");
  // Checked as text: converted to the unsigned counter, -1 would silently become 2^64 - 1.
  encode->add_option("--counter", options->counter, "Alive counter value (with --mapping; default 0)")
      ->check(
          [](const std::string& text) {
            const auto first = text.find_first_not_of(" \t");
            if (first == std::string::npos || text[first] != '-') return std::string{};
            return text + " is negative; an alive counter is 0 or more";
          },
          "NON-NEGATIVE");
  encode->callback([options] { command_exit_status() = run_encode(*options); });
}

}  // namespace hilemu::hil
