// The codec against an independent reference: every vector in ../shared/dbc-vectors/*.jsonl
// (produced with cantools and cross-checked bit by bit; format in that folder's README).
// - decode / decode_ref: raw values exactly (64-bit for big_int vectors), physical values within
//   1e-9 relative (exactly where the reference value is an integer), and the set of active
//   (multiplexed) signals exactly;
// - encode: byte-exact payload with unused bits 0 (`data`) and 1 (`data_pad1`), including the
//   off-grid values that must round to nearest and the `strict: false` ones (range check off);
// - message lines: the parsed definition (ids, lengths, bit layouts, scaling, multiplexing,
//   start values) matches the reference's.

#include <gtest/gtest.h>

#include <bit>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dbc/parser.hpp"
#include "dbc/text_encoding.hpp"
#include "tests/dbc/corpus.hpp"

namespace hilemu::dbc {
namespace {

using nlohmann::json;

std::vector<std::string> vector_files() {
  std::vector<std::string> names;
  if (!test::shared_corpus_present()) return {"shared_corpus_missing"};
  for (const auto& entry : std::filesystem::directory_iterator(test::shared_directory() / "dbc-vectors")) {
    if (entry.path().extension() == ".jsonl") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::uint8_t> from_hex(const std::string& text) {
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i + 1 < text.size(); i += 2) {
    bytes.push_back(static_cast<std::uint8_t>(std::stoul(text.substr(i, 2), nullptr, 16)));
  }
  return bytes;
}

std::string to_hex(const Frame& frame) {
  static constexpr char digits[] = "0123456789abcdef";
  std::string text;
  for (std::size_t i = 0; i < frame.length; ++i) {
    text.push_back(digits[frame.data[i] >> 4]);
    text.push_back(digits[frame.data[i] & 0xF]);
  }
  return text;
}

double to_double(const json& value) {
  if (value.is_string()) {
    const std::string text = value.get<std::string>();
    if (text == "nan") return std::nan("");
    if (text == "inf") return INFINITY;
    if (text == "-inf") return -INFINITY;
    ADD_FAILURE() << "unexpected number string " << text;
    return 0.0;
  }
  return value.get<double>();
}

// Decimal text of a raw value as the reference writes it, for exact comparison.
std::string raw_text(const Signal& signal, std::uint64_t raw) {
  if (signal.value_type() == ValueType::integer) {
    return signal.is_signed() ? std::to_string(signal.raw_to_integer(raw)) : std::to_string(raw);
  }
  return {};
}

// The reference reads files as Windows-1252 while the database keeps the bytes: either reading matches.
bool same_text(const std::string& ours, const std::string& reference) {
  return ours == reference || windows_1252_to_utf8(ours) == reference;
}

bool close_enough(double expected, double actual) {
  if (std::isnan(expected)) return std::isnan(actual);
  if (std::isinf(expected)) return actual == expected;
  return std::fabs(actual - expected) <= 1e-9 * std::max(1.0, std::fabs(expected));
}

// Deliberate differences from the reference. vw_pq's Motor_2 marks its multiplexer `m` without a
// value and names it in SG_MUL_VAL_; the reference then never decodes the multiplexed signals, we
// decode the one the multiplexer selects (with a warning at vw_pq.dbc:394). Only signals the
// multiplexer selects may differ; encode vectors of the message are not compared.
bool multiplexing_deviation(const std::string& file, const Message& message) {
  return file == "opendbc__vw_pq" && message.name() == "Motor_2";
}

class VectorFile : public ::testing::TestWithParam<std::string> {};

TEST_P(VectorFile, MatchesReference) {
  if (GetParam() == "shared_corpus_missing") GTEST_SKIP() << test::missing_corpus_message();
  std::ifstream stream(test::shared_directory() / "dbc-vectors" / (GetParam() + ".jsonl"));
  ASSERT_TRUE(stream) << GetParam();

  std::optional<Database> database;
  std::size_t decoded = 0, encoded = 0, lines = 0, deviating = 0;
  std::optional<json> summary;
  std::vector<double> values;
  std::vector<SignalState> states;
  std::string line;
  while (std::getline(stream, line)) {
    ++lines;
    const json record = json::parse(line);
    const std::string type = record.at("type");
    if (type == "file") {
      const std::string path = (test::shared_directory() / "dbc" / record.at("dbc").get<std::string>()).string();
      LoadResult result = load_file(path);
      for (const Diagnostic& diagnostic : result.diagnostics) {
        if (diagnostic.severity == Severity::error) ADD_FAILURE() << to_string(diagnostic);
      }
      ASSERT_TRUE(result.ok()) << path;
      database = std::move(result.database);
      values.assign(database->max_signal_count(), 0.0);
      states.assign(database->max_signal_count(), SignalState::missing);
      continue;
    }
    if (type == "summary") summary = record;
    if (type == "summary" || type == "skip") continue;
    ASSERT_TRUE(database.has_value());
    const auto id = record.at("frame_id").get<std::uint32_t>();
    const bool extended = record.at("extended").get<bool>();
    const Message* message = database->find_message(id, extended);
    ASSERT_NE(message, nullptr) << GetParam() << " line " << lines << ": no message with id " << id;
    const std::string context = GetParam() + " line " + std::to_string(lines) + " " + message->name();

    if (type == "message") {
      EXPECT_EQ(message->name(), record.at("message").get<std::string>()) << context;
      EXPECT_EQ(message->length(), record.at("length").get<std::uint32_t>()) << context;
      EXPECT_EQ(message->is_fd(), record.at("is_fd").get<bool>() || message->length() > 8) << context;
      EXPECT_EQ(message->dbc_id(), record.at("dbc_id").get<std::uint32_t>()) << context;
      if (!record.at("cycle_time").is_null()) {
        ASSERT_TRUE(message->cycle_time().has_value()) << context;
        EXPECT_EQ(message->cycle_time()->count(), record.at("cycle_time").get<long>()) << context;
      }
      const json& signals = record.at("signals");
      ASSERT_EQ(message->signals().size(), signals.size()) << context;
      // The reference lists signals in its own order (by position); match them by name.
      for (const json& expected : signals) {
        const Signal* found = message->find_signal(expected.at("name").get<std::string>());
        ASSERT_NE(found, nullptr) << context << " has no signal " << expected.at("name");
        const Signal& signal = *found;
        const std::string where = context + "." + signal.name();
        EXPECT_EQ(signal.start_bit(), expected.at("start").get<std::uint32_t>()) << where;
        EXPECT_EQ(signal.length(), expected.at("length").get<std::uint32_t>()) << where;
        EXPECT_EQ(signal.byte_order() == ByteOrder::big_endian, expected.at("byte_order") == "big_endian") << where;
        EXPECT_EQ(signal.value_type() != ValueType::integer, expected.at("is_float").get<bool>()) << where;
        if (signal.value_type() == ValueType::integer) {
          EXPECT_EQ(signal.is_signed(), expected.at("is_signed").get<bool>()) << where;
        }
        EXPECT_EQ(signal.factor(), expected.at("scale").get<double>()) << where;
        EXPECT_EQ(signal.offset(), expected.at("offset").get<double>()) << where;
        if (expected.at("minimum").is_null()) {
          EXPECT_FALSE(signal.has_range()) << where;
        } else {
          EXPECT_EQ(signal.minimum(), expected.at("minimum").get<double>()) << where;
          EXPECT_EQ(signal.maximum(), expected.at("maximum").get<double>()) << where;
        }
        EXPECT_TRUE(
            same_text(signal.unit(), expected.at("unit").is_null() ? "" : expected.at("unit").get<std::string>()))
            << where << ": " << signal.unit();
        if (!expected.at("multiplexer_signal").is_null()) {
          ASSERT_TRUE(signal.multiplexer_index().has_value()) << where;
          EXPECT_EQ(message->signals()[*signal.multiplexer_index()].name(),
                    expected.at("multiplexer_signal").get<std::string>())
              << where;
          for (const json& value : expected.at("multiplexer_ids")) {
            EXPECT_TRUE(signal.selected_by(value.get<std::uint64_t>())) << where << " mux " << value;
          }
        } else {
          EXPECT_FALSE(signal.is_multiplexed()) << where;
        }
        if (!expected.at("initial").is_null() && !expected.at("initial").is_string()) {
          ASSERT_TRUE(signal.start_value().has_value()) << where;
          EXPECT_TRUE(close_enough(to_double(expected.at("initial")), *signal.start_value())) << where;
        }
        if (!expected.at("choices").is_null()) {
          EXPECT_EQ(signal.value_descriptions().entries().size(), expected.at("choices").size()) << where;
          for (const auto& [value, name] : expected.at("choices").items()) {
            const std::string* description = signal.value_descriptions().find(std::stoll(value));
            ASSERT_NE(description, nullptr) << where << " value " << value;
            EXPECT_TRUE(same_text(*description, name.get<std::string>())) << where << ": " << *description;
          }
        }
      }
      continue;
    }

    if (type == "decode" || type == "decode_ref") {
      Frame frame;
      frame.id = id;
      frame.extended = extended;
      const auto bytes = from_hex(record.at("data").get<std::string>());
      ASSERT_LE(bytes.size(), Frame::max_fd_length) << context;
      frame.length = static_cast<std::uint8_t>(bytes.size());
      std::copy(bytes.begin(), bytes.end(), frame.data.begin());
      const DecodeResult result = database->decode(frame, values, states);
      ASSERT_EQ(result.message, message) << context;
      const json& raw = record.at("raw");
      const json& physical = record.at("phys");
      const bool deviation = multiplexing_deviation(GetParam(), *message);
      if (!deviation) {
        EXPECT_EQ(result.valid_signals, raw.size()) << context;
      }
      for (std::size_t i = 0; i < message->signals().size(); ++i) {
        const Signal& signal = message->signals()[i];
        const std::string where = context + "." + signal.name() + " data " + record.at("data").get<std::string>();
        if (deviation && signal.is_multiplexed() && !raw.contains(signal.name())) {
          const Signal& multiplexer = message->signals()[*signal.multiplexer_index()];
          EXPECT_EQ(states[i] == SignalState::valid, signal.selected_by(multiplexer.extract_raw(frame))) << where;
          continue;
        }
        if (!raw.contains(signal.name())) {
          EXPECT_NE(states[i], SignalState::valid) << where << " decoded but the reference has it inactive";
          continue;
        }
        ASSERT_EQ(states[i], SignalState::valid) << where;
        const json& expected_raw = raw.at(signal.name());
        const std::uint64_t bits = signal.extract_raw(frame);
        if (signal.value_type() == ValueType::integer) {
          EXPECT_EQ(raw_text(signal, bits), expected_raw.dump()) << where;
        } else {
          EXPECT_TRUE(close_enough(to_double(expected_raw),
                                   signal.value_type() == ValueType::ieee_float
                                       ? static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)))
                                       : std::bit_cast<double>(bits)))
              << where;
        }
        const json& expected = physical.at(signal.name());
        if (expected.is_number_integer() && !record.value("big_int", false)) {
          EXPECT_EQ(values[i], expected.get<double>()) << where;
        } else if (!record.value("big_int", false) || !expected.is_number_integer()) {
          EXPECT_TRUE(close_enough(to_double(expected), values[i]))
              << where << " expected " << expected.dump() << " decoded " << values[i];
        }
      }
      ++decoded;
      continue;
    }

    if (type == "encode") {
      if (multiplexing_deviation(GetParam(), *message)) {
        ++deviating;
        continue;
      }
      const bool big = record.value("big_int", false);
      const bool strict = record.value("strict", true);
      std::vector<std::optional<double>> given(message->signals().size());
      const json& physical = record.at("phys");
      // Raw values beyond 2^53 do not survive JSON-as-double: those are written as raw bits below.
      std::vector<std::pair<const Signal*, std::uint64_t>> exact_raw;
      for (const auto& [name, value] : physical.items()) {
        const auto index = message->signal_index(name);
        ASSERT_TRUE(index.has_value()) << context << " signal " << name;
        const json& raw = record.at("raw").at(name);
        if (big && raw.is_number_integer() && std::fabs(raw.get<double>()) > 9007199254740992.0) {
          exact_raw.emplace_back(&message->signals()[*index],
                                 raw.is_number_unsigned() ? raw.get<std::uint64_t>()
                                                          : static_cast<std::uint64_t>(raw.get<std::int64_t>()));
          continue;
        }
        given[*index] = to_double(value);
      }
      for (const std::uint8_t fill : {std::uint8_t{0x00}, std::uint8_t{0xFF}}) {
        Frame frame;
        EncodeOptions options;
        options.fill_byte = fill;
        options.check_range = strict;
        const EncodeResult result = message->encode(given, frame, options);
        ASSERT_TRUE(result) << context << ": " << to_string(result.status) << " for signal "
                            << message->signals()[result.signal_index].name();
        for (const auto& [signal, bits] : exact_raw) signal->insert_raw(bits, frame);
        const std::string expected = record.at(fill == 0 ? "data" : "data_pad1").get<std::string>();
        EXPECT_EQ(to_hex(frame), expected) << context << " fill " << int(fill) << " phys " << physical.dump();
      }
      if (strict) {
        // The reference value is inside [minimum, maximum]: the range check must accept it.
        Frame frame;
        EXPECT_TRUE(message->encode(given, frame)) << context;
      }
      ++encoded;
      continue;
    }
    FAIL() << "unknown record type " << type;
  }
  // Every vector the file announces was checked (a truncated or misread file cannot pass silently).
  ASSERT_TRUE(summary.has_value()) << GetParam() << " has no summary line";
  EXPECT_EQ(decoded, summary->value("decode", std::size_t{0}) + summary->value("decode_ref", std::size_t{0}));
  EXPECT_EQ(encoded + deviating, summary->value("encode", std::size_t{0}));
  RecordProperty("decoded", static_cast<int>(decoded));
  RecordProperty("encoded", static_cast<int>(encoded));
}

INSTANTIATE_TEST_SUITE_P(Corpus, VectorFile, ::testing::ValuesIn(vector_files()),
                         [](const ::testing::TestParamInfo<std::string>& parameter) {
                           std::string name = parameter.param;
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace hilemu::dbc
