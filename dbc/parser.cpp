// The DBC grammar: a scannerless recursive-descent reader over the file's bytes. Each statement starts
// with a keyword; after a syntax error the reader reports it and resumes at the next line that starts
// with a keyword, so one bad line does not hide the problems (or the content) of the rest.
//
// Nothing here recurses or backtracks: every loop consumes input, so any byte sequence is read in
// linear time, and every access is bounds-checked through Cursor.

#include "dbc/parser.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <system_error>

#include "common/regular_file.hpp"
#include "dbc/database_builder.hpp"

namespace hilemu::dbc {

namespace detail {
namespace {

constexpr std::string_view keywords[] = {"VERSION",
                                         "NS_",
                                         "NS_DESC_",
                                         "BS_",
                                         "BU_",
                                         "BO_",
                                         "SG_",
                                         "BO_TX_BU_",
                                         "EV_",
                                         "ENVVAR_DATA_",
                                         "EV_DATA_",
                                         "VAL_TABLE_",
                                         "VAL_",
                                         "CM_",
                                         "BA_DEF_",
                                         "BA_DEF_REL_",
                                         "BA_DEF_DEF_",
                                         "BA_DEF_DEF_REL_",
                                         "BA_",
                                         "BA_REL_",
                                         "SIG_VALTYPE_",
                                         "SIG_GROUP_",
                                         "SG_MUL_VAL_",
                                         "SGTYPE_",
                                         "SGTYPE_VAL_",
                                         "SIG_TYPE_REF_",
                                         "BA_DEF_SGTYPE_",
                                         "BA_SGTYPE_",
                                         "SIGTYPE_VALTYPE_",
                                         "CAT_DEF_",
                                         "CAT_",
                                         "FILTER",
                                         "BU_SG_REL_",
                                         "BU_EV_REL_",
                                         "BU_BO_REL_"};

bool is_keyword(std::string_view word) {
  return std::find(std::begin(keywords), std::end(keywords), word) != std::end(keywords);
}

constexpr bool is_word_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }
constexpr bool is_inline_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Thrown after a syntax error has been reported; the statement loop catches it and recovers.
struct StatementFailed {};

struct Number {
  double value = 0.0;
  bool is_integer = false;  // no fraction, no exponent
  bool negative = false;
  std::uint64_t magnitude = 0;  // valid when is_integer and !overflow
  bool overflow = false;        // integer magnitude above 2^64 - 1
  std::string_view text;
  SourceLocation location;
};

class Cursor {
 public:
  explicit Cursor(std::string_view text) : text_(text) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
    line_start_ = pos_;
  }

  bool at_end() const noexcept { return pos_ >= text_.size(); }
  char peek(std::size_t ahead = 0) const noexcept { return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0'; }
  SourceLocation location() const noexcept {
    return {line_, static_cast<std::uint32_t>(std::min<std::size_t>(pos_ - line_start_ + 1, UINT32_MAX))};
  }
  std::size_t position() const noexcept { return pos_; }
  // Where the last token ended: a missing ';' is reported there, not at the next statement.
  SourceLocation token_end() const noexcept { return token_end_; }
  void mark_token_end() noexcept { token_end_ = location(); }

  void advance() noexcept {
    if (at_end()) return;
    if (text_[pos_] == '\n') {
      ++line_;
      line_start_ = pos_ + 1;
    }
    ++pos_;
  }
  // Spaces, and `//` comments to the end of their line (not DBC syntax, but some writers and hand
  // editors add them and other parsers skip them); each comment's position is kept for a warning.
  // Strings are read by string(), never here, so a `//` inside quotes stays text.
  void skip_space() {
    while (!at_end()) {
      const char c = text_[pos_];
      if (c == '\n' || is_inline_space(c)) {
        advance();
      } else if (!skip_comment()) {
        break;
      }
    }
  }
  void skip_inline_space() {
    while (!at_end()) {
      if (is_inline_space(text_[pos_])) {
        ++pos_;
      } else if (!skip_comment()) {
        break;
      }
    }
  }
  // Where each skipped `//` comment started, in file order.
  const std::vector<SourceLocation>& comments() const noexcept { return comments_; }
  bool at_line_end() const noexcept { return at_end() || text_[pos_] == '\n'; }
  bool accept(char c) noexcept {
    if (at_end() || text_[pos_] != c) return false;
    advance();
    mark_token_end();
    return true;
  }
  std::string_view peek_word() const noexcept {
    std::size_t end = pos_;
    while (end < text_.size() && is_word_char(text_[end])) ++end;
    return text_.substr(pos_, end - pos_);
  }
  std::string_view word() noexcept {
    const std::string_view result = peek_word();
    pos_ += result.size();
    if (!result.empty()) mark_token_end();
    return result;
  }
  void skip_to_next_line() noexcept {
    while (!at_end() && text_[pos_] != '\n') ++pos_;
    advance();
  }

  // Number at the cursor: [+-] digits [. digits] [(e|E) [+-] digits], or [+-] . digits ...
  // Returns nullopt (cursor unchanged) when there is none or when it runs into a word character.
  std::optional<Number> number() noexcept {
    std::size_t end = pos_;
    Number result;
    result.location = location();
    if (end < text_.size() && (text_[end] == '+' || text_[end] == '-')) {
      result.negative = text_[end] == '-';
      ++end;
    }
    const std::size_t mantissa = end;
    std::size_t digits = 0;
    while (end < text_.size() && is_digit(text_[end])) ++end, ++digits;
    bool fraction = false;
    if (end < text_.size() && text_[end] == '.') {
      fraction = true;
      ++end;
      while (end < text_.size() && is_digit(text_[end])) ++end, ++digits;
    }
    if (digits == 0) return std::nullopt;
    bool exponent = false;
    if (end < text_.size() && (text_[end] == 'e' || text_[end] == 'E')) {
      std::size_t after = end + 1;
      if (after < text_.size() && (text_[after] == '+' || text_[after] == '-')) ++after;
      if (after < text_.size() && is_digit(text_[after])) {
        exponent = true;
        end = after;
        while (end < text_.size() && is_digit(text_[end])) ++end;
      }
    }
    if (end < text_.size() && is_word_char(text_[end])) return std::nullopt;  // e.g. "2017_5"

    result.text = text_.substr(pos_, end - pos_);
    const std::string_view unsigned_text = text_.substr(mantissa, end - mantissa);
    result.is_integer = !fraction && !exponent;
    if (result.is_integer) {
      const auto [ptr, error] =
          std::from_chars(unsigned_text.data(), unsigned_text.data() + unsigned_text.size(), result.magnitude);
      (void)ptr;
      result.overflow = error != std::errc{};
    }
    if (result.is_integer && !result.overflow && result.magnitude <= (std::uint64_t{1} << 53)) {
      result.value = static_cast<double>(result.magnitude);  // exact; the common case, and fast
    } else {
      // from_chars does not take a leading '+'; the sign is applied separately.
      const auto [ptr, error] =
          std::from_chars(unsigned_text.data(), unsigned_text.data() + unsigned_text.size(), result.value);
      (void)ptr;
      if (error != std::errc{} && !result.is_integer) return std::nullopt;  // out of double range
      if (error != std::errc{}) result.value = std::numeric_limits<double>::infinity();
    }
    if (result.negative) result.value = -result.value;
    pos_ = end;
    mark_token_end();
    return result;
  }

  // String at the cursor (which must be at '"'). \" and \\ are escapes; other backslashes stay.
  // Returns nullopt when the string is not terminated (the cursor is then at the end).
  std::optional<std::string> string() {
    advance();  // opening quote
    std::string result;
    std::size_t run = pos_;
    while (!at_end()) {
      const char c = text_[pos_];
      if (c == '"') {
        result.append(text_.substr(run, pos_ - run));
        advance();
        mark_token_end();
        return result;
      }
      if (c == '\\' && pos_ + 1 < text_.size() && (text_[pos_ + 1] == '"' || text_[pos_ + 1] == '\\')) {
        result.append(text_.substr(run, pos_ - run));
        result.push_back(text_[pos_ + 1]);
        advance();
        advance();
        run = pos_;
        continue;
      }
      advance();
    }
    return std::nullopt;
  }

 private:
  // A `//` comment at the cursor: skipped up to (not including) the line end.
  bool skip_comment() {
    if (text_[pos_] != '/' || pos_ + 1 >= text_.size() || text_[pos_ + 1] != '/') return false;
    comments_.push_back(location());
    while (!at_end() && text_[pos_] != '\n') ++pos_;
    return true;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  std::uint32_t line_ = 1;
  std::size_t line_start_ = 0;
  SourceLocation token_end_{1, 1};
  std::vector<SourceLocation> comments_;
};

std::string quote_text(std::string_view text, std::size_t limit = 24) {
  std::string result = "'";
  result.append(text.substr(0, limit));
  if (text.size() > limit) result += "...";
  result += "'";
  return result;
}

class StatementParser {
 public:
  StatementParser(std::string_view text, DiagnosticSink& sink) : cursor_(text), sink_(sink) {}

  ParsedFile run() {
    while (true) {
      cursor_.skip_space();
      if (cursor_.at_end()) break;
      if (sink_.error_limit_reached()) {
        sink_.error(DiagnosticCode::too_many_errors, cursor_.location(), "too many errors; stopped reading the file");
        break;
      }
      if (cursor_.accept(';')) continue;  // stray separator
      const SourceLocation location = cursor_.location();
      const std::string_view keyword = cursor_.word();
      try {
        if (keyword.empty()) {
          fail(location, "expected a DBC keyword (BO_, SG_, CM_, BA_, VAL_, ...), found " + found());
        }
        statement(keyword, location);
        previous_ = keyword;
      } catch (const StatementFailed&) {
        previous_ = keyword;  // a broken SG_ still belongs to its BO_
        recover();
      }
    }
    for (const SourceLocation comment : cursor_.comments()) {
      sink_.warning(DiagnosticCode::line_comment, comment,
                    "'//' comment is not DBC syntax; skipped to the end of the line");
    }
    return std::move(file_);
  }

 private:
  // --- reporting --------------------------------------------------------------------------------
  [[noreturn]] void fail(SourceLocation location, std::string message) {
    sink_.error(DiagnosticCode::syntax, location, std::move(message));
    throw StatementFailed{};
  }
  [[noreturn]] void fail_expected(std::string_view what) {
    cursor_.skip_inline_space();
    fail(cursor_.location(), "expected " + std::string(what) + ", found " + found());
  }
  // What is at the cursor, for "expected X, found Y".
  std::string found() const {
    if (cursor_.at_end()) return "end of file";
    const char c = cursor_.peek();
    if (c == '\n') return "end of line";
    if (is_word_char(c)) return quote_text(cursor_.peek_word());
    if (c == '"') return "a string";
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7F) {
      static constexpr char hex[] = "0123456789ABCDEF";
      return std::string("byte 0x") + hex[byte >> 4] + hex[byte & 0xF];
    }
    return quote_text(std::string_view(&c, 1));
  }

  void recover() {
    // The failed statement may have stopped anywhere on its line; resume at the next line that
    // starts with a keyword.
    while (!cursor_.at_end()) {
      cursor_.skip_to_next_line();
      cursor_.skip_inline_space();
      if (is_keyword(cursor_.peek_word())) return;
    }
  }

  // --- tokens -----------------------------------------------------------------------------------
  void expect(char c, std::string_view what) {
    cursor_.skip_space();
    if (!cursor_.accept(c)) fail_expected("'" + std::string(1, c) + "' " + std::string(what));
  }
  std::string_view expect_word(std::string_view what) {
    cursor_.skip_space();
    const std::string_view word = cursor_.word();
    if (word.empty()) fail_expected(what);
    return word;
  }
  // A name of a node, message, signal, table or variable: a C identifier (or, tolerated with a
  // warning, one that starts with a digit).
  std::string expect_name(std::string_view what) {
    cursor_.skip_space();
    const SourceLocation location = cursor_.location();
    const std::string_view word = expect_word(what);
    check_name(word, location);
    return std::string(word);
  }
  void check_name(std::string_view word, SourceLocation location) {
    if (is_digit(word.front())) {
      sink_.warning(DiagnosticCode::name_starts_with_digit, location,
                    "name " + quote_text(word, 64) + " starts with a digit (not allowed by the DBC grammar; accepted)");
    }
  }
  Number expect_number(std::string_view what) {
    cursor_.skip_space();
    const auto number = cursor_.number();
    if (!number) fail_expected(what);
    if (number->text.find('.') != std::string_view::npos) {
      const std::size_t dot = number->text.find('.');
      if (dot == 0 || !is_digit(number->text[dot - 1])) {
        sink_.warning(DiagnosticCode::number_without_leading_digit, number->location,
                      "number " + quote_text(number->text) + " has no digit before the decimal point (accepted)");
      }
    }
    return *number;
  }
  double expect_real(std::string_view what) {
    const Number number = expect_number(what);
    if (!std::isfinite(number.value)) fail(number.location, "number " + quote_text(number.text) + " is out of range");
    return number.value;
  }
  std::uint64_t expect_unsigned(std::string_view what, std::uint64_t maximum) {
    const Number number = expect_number(what);
    if (!number.is_integer || number.negative) {
      fail(number.location,
           "expected " + std::string(what) + " (a non-negative integer), found " + quote_text(number.text));
    }
    if (number.overflow || number.magnitude > maximum) {
      fail(number.location, std::string(what) + " " + quote_text(number.text) + " is too large (at most " +
                                std::to_string(maximum) + ")");
    }
    return number.magnitude;
  }
  std::uint32_t expect_message_id() { return static_cast<std::uint32_t>(expect_unsigned("message id", UINT32_MAX)); }
  std::string expect_string(std::string_view what) {
    cursor_.skip_space();
    if (cursor_.peek() != '"' || cursor_.at_end()) fail_expected(what);
    const SourceLocation location = cursor_.location();
    auto text = cursor_.string();
    if (!text) fail(location, "string starting here is not terminated (missing '\"')");
    return std::move(*text);
  }
  // `word_as_string`: an attribute's value, which Vector's tools may write as a bare word
  // (`BA_ "NodeText" BU_ Node _Value_2;`, cantools issue 392): the word is the string.
  RawValue expect_value(std::string_view what, bool word_as_string = false) {
    cursor_.skip_space();
    RawValue value;
    value.location = cursor_.location();
    if (cursor_.peek() == '"' && !cursor_.at_end()) {
      value.is_string = true;
      value.text = expect_string(what);
      return value;
    }
    if (word_as_string && !cursor_.at_end() &&
        (std::isalpha(static_cast<unsigned char>(cursor_.peek())) != 0 || cursor_.peek() == '_')) {
      const std::string_view word = cursor_.word();
      sink_.warning(DiagnosticCode::unquoted_string, value.location,
                    "attribute value " + quote_text(word, 64) + " without quotes (read as that string)");
      value.is_string = true;
      value.text = std::string(word);
      return value;
    }
    const Number number = expect_number(what);
    value.text = std::string(number.text);
    value.number = number.value;
    if (number.is_integer && !number.overflow) {
      if (!number.negative && number.magnitude <= static_cast<std::uint64_t>(INT64_MAX)) {
        value.is_integer = true;
        value.integer = static_cast<std::int64_t>(number.magnitude);
      } else if (!number.negative) {
        // 64-bit unsigned values above INT64_MAX keep their bit pattern.
        value.is_integer = true;
        value.integer = static_cast<std::int64_t>(number.magnitude);
      } else if (number.magnitude <= static_cast<std::uint64_t>(INT64_MAX) + 1U) {
        value.is_integer = true;
        value.integer = static_cast<std::int64_t>(0U - number.magnitude);
      }
    }
    return value;
  }
  // `;` closing a statement. Missing before the next statement: warning (real files do this).
  void end_statement(std::string_view keyword) {
    const SourceLocation end = cursor_.token_end();
    cursor_.skip_space();
    if (cursor_.accept(';')) return;
    if (cursor_.at_end() || is_keyword(cursor_.peek_word())) {
      sink_.warning(DiagnosticCode::missing_semicolon, end,
                    "missing ';' after " + std::string(keyword) + " statement (accepted)");
      return;
    }
    fail_expected("';' to end the " + std::string(keyword) + " statement");
  }
  // Skips a statement we do not model, string-aware, up to its ';'.
  void skip_statement(std::string_view keyword, SourceLocation location) {
    sink_.warning(DiagnosticCode::unsupported_statement, location,
                  std::string(keyword) + " statement is not supported and was skipped");
    while (true) {
      cursor_.skip_space();
      if (cursor_.at_end()) return;
      const char c = cursor_.peek();
      if (c == ';') {
        cursor_.advance();
        return;
      }
      if (c == '"') {
        const SourceLocation string_location = cursor_.location();
        if (!cursor_.string()) fail(string_location, "string starting here is not terminated (missing '\"')");
        continue;
      }
      if (is_word_char(c)) {
        if (is_keyword(cursor_.peek_word())) return;
        cursor_.word();
        continue;
      }
      cursor_.advance();
    }
  }

  // --- statements -------------------------------------------------------------------------------
  void statement(std::string_view keyword, SourceLocation location) {
    if (keyword == "VERSION") return version();
    if (keyword == "NS_") return symbols(location);
    if (keyword == "BS_") return bit_timing();
    if (keyword == "BU_") return nodes();
    if (keyword == "VAL_TABLE_") return value_table(location);
    if (keyword == "BO_") return message(location);
    if (keyword == "SG_") return signal(location);
    if (keyword == "BO_TX_BU_") return transmitters(location);
    if (keyword == "EV_") return environment_variable(location);
    if (keyword == "ENVVAR_DATA_") return environment_data(location);
    if (keyword == "CM_") return comment(location);
    if (keyword == "BA_DEF_") return attribute_definition(location, false);
    if (keyword == "BA_DEF_REL_") return attribute_definition(location, true);
    if (keyword == "BA_DEF_DEF_") return attribute_default(location, false);
    if (keyword == "BA_DEF_DEF_REL_") return attribute_default(location, true);
    if (keyword == "BA_") return attribute_value(location);
    if (keyword == "BA_REL_") return relation_value(location);
    if (keyword == "VAL_") return value_descriptions(location);
    if (keyword == "SIG_VALTYPE_") return signal_value_type(location);
    if (keyword == "SIG_GROUP_") return signal_group(location);
    if (keyword == "SG_MUL_VAL_") return multiplex_values(location);
    if (is_keyword(keyword)) return skip_statement(keyword, location);
    fail(location,
         "unknown statement " + quote_text(keyword) + "; expected a DBC keyword (BO_, SG_, CM_, BA_, VAL_, ...)");
  }

  void version() { file_.version = expect_string("version string after VERSION"); }

  void symbols(SourceLocation location) {
    expect(':', "after NS_");
    // The symbol list is the indented block below NS_ (its entries are keywords themselves).
    while (true) {
      cursor_.skip_space();
      const SourceLocation here = cursor_.location();
      const std::string_view word = cursor_.peek_word();
      if (word.empty() || word == "BS_" || word == "BU_" || word == "BO_") return;
      if (here.line != location.line && here.column == 1) return;
      file_.symbols.emplace_back(cursor_.word());
    }
  }

  void bit_timing() {
    expect(':', "after BS_");
    cursor_.skip_inline_space();
    if (is_digit(cursor_.peek())) {
      expect_unsigned("baud rate", UINT32_MAX);
      expect(':', "after the baud rate");
      expect_unsigned("BTR1", UINT32_MAX);
      expect(',', "between BTR1 and BTR2");
      expect_unsigned("BTR2", UINT32_MAX);
    }
    cursor_.skip_space();
    cursor_.accept(';');
  }

  void nodes() {
    expect(':', "after BU_");
    while (true) {
      cursor_.skip_space();
      if (cursor_.accept(',')) continue;
      const SourceLocation location = cursor_.location();
      const std::string_view word = cursor_.peek_word();
      if (word.empty() || is_keyword(word)) return;
      cursor_.word();
      check_name(word, location);
      Node node;
      node.name = std::string(word);
      node.location = location;
      file_.nodes.push_back(std::move(node));
    }
  }

  // Pairs `value "description"` up to ';' (VAL_TABLE_ and VAL_).
  std::vector<std::pair<RawValue, std::string>> value_pairs(std::string_view keyword) {
    std::vector<std::pair<RawValue, std::string>> entries;
    while (true) {
      cursor_.skip_space();
      const char c = cursor_.peek();
      if (cursor_.at_end() || c == ';' || (is_word_char(c) && is_keyword(cursor_.peek_word()))) break;
      RawValue value = expect_value("a raw value or ';'");
      if (value.is_string) fail(value.location, "expected a raw value (a number) before the description");
      std::string description = expect_string("a description string after the value");
      entries.emplace_back(std::move(value), std::move(description));
    }
    end_statement(keyword);
    return entries;
  }

  void value_table(SourceLocation location) {
    ValueTable table;
    table.location = location;
    table.name = expect_name("value table name");
    auto pairs = value_pairs("VAL_TABLE_");
    std::vector<ValueDescription> entries;
    entries.reserve(pairs.size());
    for (auto& [value, description] : pairs) {
      if (!value.is_integer) {
        sink_.warning(
            DiagnosticCode::invalid_value, value.location,
            "value " + quote_text(value.text) + " in VAL_TABLE_ " + table.name + " is not an integer; entry ignored");
        continue;
      }
      entries.push_back({value.integer, std::move(description)});
    }
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.value < b.value; });
    entries.erase(
        std::unique(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.value == b.value; }),
        entries.end());
    table.values = ValueDescriptions(std::move(entries));
    file_.value_tables.push_back(std::move(table));
  }

  void message(SourceLocation location) {
    RawMessage message;
    message.location = location;
    message.dbc_id = expect_message_id();
    message.name = expect_name("message name");
    expect(':', "after the message name");
    message.length = static_cast<std::uint32_t>(expect_unsigned("message length (bytes)", UINT32_MAX));
    cursor_.skip_inline_space();
    if (!cursor_.at_line_end()) {
      const SourceLocation sender = cursor_.location();
      const std::string_view word = cursor_.peek_word();
      if (!word.empty() && !is_keyword(word)) {
        cursor_.word();
        check_name(word, sender);
        message.transmitter = std::string(word);
      }
    }
    file_.messages.push_back(std::move(message));
  }

  void signal(SourceLocation location) {
    if (file_.messages.empty()) fail(location, "SG_ outside a message (no BO_ before it)");
    if (previous_ != "BO_" && previous_ != "SG_") {
      sink_.warning(DiagnosticCode::syntax, location,
                    "SG_ does not follow its BO_ directly; attached to message " + file_.messages.back().name);
    }
    RawSignal signal;
    signal.location = location;
    signal.name = expect_name("signal name");
    cursor_.skip_space();
    if (cursor_.peek() != ':') {
      const SourceLocation indicator_location = cursor_.location();
      const std::string_view indicator = cursor_.word();
      if (indicator == "m") {
        sink_.warning(DiagnosticCode::undefined_multiplexer, indicator_location,
                      "multiplexer indicator 'm' of signal " + quote_text(signal.name, 64) +
                          " has no value; ignored (SG_MUL_VAL_ may still use the signal as a multiplexer)");
      } else if (!multiplex_indicator(indicator, signal)) {
        fail(indicator_location, "expected ':' or a multiplexer indicator (M, mN, mNM) after signal " +
                                     quote_text(signal.name, 64) + ", found " +
                                     (indicator.empty() ? found() : quote_text(indicator)));
      }
    }
    expect(':', "after the signal name");
    signal.start_bit = static_cast<std::uint32_t>(expect_unsigned("start bit", UINT32_MAX));
    expect('|', "between start bit and length");
    cursor_.skip_space();
    signal.length_location = cursor_.location();
    signal.length = static_cast<std::uint32_t>(expect_unsigned("signal length (bits)", UINT32_MAX));
    expect('@', "before the byte order");
    cursor_.skip_space();
    const char order = cursor_.peek();
    if (order != '0' && order != '1') fail_expected("byte order '0' (Motorola) or '1' (Intel) after '@'");
    cursor_.advance();
    signal.byte_order = order == '1' ? ByteOrder::little_endian : ByteOrder::big_endian;
    cursor_.skip_space();
    const char sign = cursor_.peek();
    if (sign != '+' && sign != '-') fail_expected("value type '+' (unsigned) or '-' (signed)");
    cursor_.advance();
    signal.is_signed = sign == '-';
    expect('(', "before factor and offset");
    signal.factor = expect_real("factor");
    expect(',', "between factor and offset");
    signal.offset = expect_real("offset");
    expect(')', "after the offset");
    expect('[', "before minimum and maximum");
    signal.minimum = expect_real("minimum");
    expect('|', "between minimum and maximum");
    signal.maximum = expect_real("maximum");
    expect(']', "after the maximum");
    signal.unit = expect_string("unit string");
    // Receivers: the rest of the line, separated by commas or spaces.
    while (true) {
      cursor_.skip_inline_space();
      if (cursor_.at_line_end()) break;
      if (cursor_.accept(',')) continue;
      const SourceLocation receiver = cursor_.location();
      const std::string_view word = cursor_.word();
      if (word.empty()) fail_expected("a receiver node name or end of line");
      check_name(word, receiver);
      if (word != "Vector__XXX") signal.receivers.emplace_back(word);
    }
    file_.messages.back().signals.push_back(std::move(signal));
  }

  static bool multiplex_indicator(std::string_view text, RawSignal& signal) {
    if (text == "M") {
      signal.is_multiplexer = true;
      return true;
    }
    if (text.size() < 2 || text.front() != 'm') return false;
    std::string_view digits = text.substr(1);
    if (digits.back() == 'M') {
      signal.is_multiplexer = true;
      digits.remove_suffix(1);
    }
    if (digits.empty() || !std::all_of(digits.begin(), digits.end(), is_digit)) return false;
    std::uint64_t value = 0;
    const auto [ptr, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    (void)ptr;
    if (error != std::errc{}) return false;
    signal.multiplexer_value = value;
    return true;
  }

  void transmitters(SourceLocation location) {
    RawTransmitters entry;
    entry.location = location;
    entry.message_id = expect_message_id();
    expect(':', "after the message id");
    while (true) {
      cursor_.skip_space();
      if (cursor_.accept(',')) continue;
      const char c = cursor_.peek();
      if (cursor_.at_end() || c == ';' || is_keyword(cursor_.peek_word())) break;
      entry.nodes.push_back(expect_name("transmitter node name"));
    }
    end_statement("BO_TX_BU_");
    file_.transmitters.push_back(std::move(entry));
  }

  void environment_variable(SourceLocation location) {
    EnvironmentVariable variable;
    variable.location = location;
    variable.name = expect_name("environment variable name");
    expect(':', "after the environment variable name");
    const auto type = expect_unsigned("environment variable type (0, 1 or 2)", 3);
    variable.type = static_cast<EnvironmentVariable::Type>(type);
    expect('[', "before minimum and maximum");
    variable.minimum = expect_real("minimum");
    expect('|', "between minimum and maximum");
    variable.maximum = expect_real("maximum");
    expect(']', "after the maximum");
    variable.unit = expect_string("unit string");
    variable.initial_value = expect_real("initial value");
    variable.id = static_cast<std::uint32_t>(expect_unsigned("environment variable id", UINT32_MAX));
    variable.access_type = std::string(expect_word("access type (DUMMY_NODE_VECTORn)"));
    while (true) {
      cursor_.skip_space();
      if (cursor_.accept(',')) continue;
      const char c = cursor_.peek();
      if (cursor_.at_end() || c == ';' || is_keyword(cursor_.peek_word())) break;
      const std::string node = expect_name("access node name");
      if (node != "Vector__XXX") variable.access_nodes.push_back(node);
    }
    end_statement("EV_");
    file_.environment_variables.push_back(std::move(variable));
  }

  void environment_data(SourceLocation location) {
    RawEnvironmentData data;
    data.location = location;
    data.name = expect_name("environment variable name");
    expect(':', "after the environment variable name");
    data.size = static_cast<std::uint32_t>(expect_unsigned("data size", UINT32_MAX));
    end_statement("ENVVAR_DATA_");
    file_.environment_data.push_back(std::move(data));
  }

  // The object keyword of CM_ / BA_ and what follows it.
  ObjectReference object_reference(bool allow_missing_signal_name, bool& missing_signal_name) {
    ObjectReference target;
    cursor_.skip_space();
    target.location = cursor_.location();
    const std::string_view keyword = cursor_.peek_word();
    if (keyword == "BU_") {
      cursor_.word();
      target.type = AttributeObjectType::node;
      target.name = expect_name("node name");
    } else if (keyword == "BO_") {
      cursor_.word();
      target.type = AttributeObjectType::message;
      target.message_id = expect_message_id();
    } else if (keyword == "SG_") {
      cursor_.word();
      target.type = AttributeObjectType::signal;
      target.message_id = expect_message_id();
      cursor_.skip_space();
      if (allow_missing_signal_name && cursor_.peek() == '"') {
        missing_signal_name = true;
        target.type = AttributeObjectType::message;
      } else {
        target.name = expect_name("signal name");
      }
    } else if (keyword == "EV_") {
      cursor_.word();
      target.type = AttributeObjectType::environment_variable;
      target.name = expect_name("environment variable name");
    } else {
      target.type = AttributeObjectType::network;
    }
    return target;
  }

  void comment(SourceLocation location) {
    RawComment entry;
    entry.location = location;
    cursor_.skip_space();
    if (is_digit(cursor_.peek())) {
      // `CM_ 145 "..."`: a message id without BO_.
      entry.target.type = AttributeObjectType::message;
      entry.target.location = cursor_.location();
      entry.target.message_id = expect_message_id();
      sink_.warning(DiagnosticCode::comment_without_object_type, location,
                    "CM_ " + std::to_string(entry.target.message_id) +
                        " has no object keyword; taken as the comment of message " +
                        std::to_string(entry.target.message_id) + " (BO_)");
    } else {
      entry.target = object_reference(true, entry.missing_signal_name);
      if (entry.target.type == AttributeObjectType::network && cursor_.peek() != '"') {
        fail_expected("BU_, BO_, SG_, EV_ or a comment string after CM_");
      }
    }
    entry.text = expect_string("comment string");
    end_statement("CM_");
    file_.comments.push_back(std::move(entry));
  }

  void attribute_definition(SourceLocation location, bool relation) {
    AttributeDefinition definition;
    definition.location = location;
    cursor_.skip_space();
    if (cursor_.peek() != '"') {
      const SourceLocation object_location = cursor_.location();
      const std::string_view object = cursor_.word();
      if (!relation && object == "BU_")
        definition.object_type = AttributeObjectType::node;
      else if (!relation && object == "BO_")
        definition.object_type = AttributeObjectType::message;
      else if (!relation && object == "SG_")
        definition.object_type = AttributeObjectType::signal;
      else if (!relation && object == "EV_")
        definition.object_type = AttributeObjectType::environment_variable;
      else if (relation && object == "BU_BO_REL_")
        definition.object_type = AttributeObjectType::node_message;
      else if (relation && object == "BU_SG_REL_")
        definition.object_type = AttributeObjectType::node_signal;
      else if (relation && object == "BU_EV_REL_")
        definition.object_type = AttributeObjectType::node_environment_variable;
      else {
        fail(object_location, std::string("expected ") +
                                  (relation ? "BU_BO_REL_, BU_SG_REL_ or BU_EV_REL_" : "BU_, BO_, SG_, EV_") +
                                  " or the attribute name, found " + (object.empty() ? found() : quote_text(object)));
      }
    } else if (relation) {
      fail_expected("BU_BO_REL_, BU_SG_REL_ or BU_EV_REL_");
    }
    definition.name = expect_string("attribute name string");
    cursor_.skip_space();
    const SourceLocation type_location = cursor_.location();
    const std::string_view type = cursor_.word();
    if (type == "INT" || type == "HEX" || type == "FLOAT") {
      definition.value_type = type == "INT"   ? AttributeValueType::integer
                              : type == "HEX" ? AttributeValueType::hex
                                              : AttributeValueType::floating_point;
      // Some writers leave the range out; accept `INT;`.
      cursor_.skip_space();
      if (cursor_.peek() != ';') {
        definition.minimum = expect_real("attribute minimum");
        definition.maximum = expect_real("attribute maximum");
      }
    } else if (type == "STRING") {
      definition.value_type = AttributeValueType::string;
    } else if (type == "ENUM") {
      definition.value_type = AttributeValueType::enumeration;
      while (true) {
        cursor_.skip_space();
        if (cursor_.peek() != '"' || cursor_.at_end()) break;
        definition.enum_labels.push_back(expect_string("enumeration label"));
        cursor_.skip_space();
        if (!cursor_.accept(',')) break;
      }
    } else {
      fail(type_location, "expected attribute type INT, HEX, FLOAT, STRING or ENUM, found " +
                              (type.empty() ? found() : quote_text(type)));
    }
    end_statement(relation ? "BA_DEF_REL_" : "BA_DEF_");
    file_.attribute_definitions.push_back(std::move(definition));
  }

  void attribute_default(SourceLocation location, bool relation) {
    RawAttributeDefault entry;
    entry.location = location;
    entry.relation = relation;
    entry.name = expect_string("attribute name string");
    entry.value = expect_value("default value", true);
    end_statement(relation ? "BA_DEF_DEF_REL_" : "BA_DEF_DEF_");
    file_.attribute_defaults.push_back(std::move(entry));
  }

  void attribute_value(SourceLocation location) {
    RawAttributeValue entry;
    entry.location = location;
    entry.name = expect_string("attribute name string");
    bool unused = false;
    entry.target = object_reference(false, unused);
    entry.value = expect_value("attribute value", true);
    end_statement("BA_");
    file_.attribute_values.push_back(std::move(entry));
  }

  void relation_value(SourceLocation location) {
    RawRelationValue entry;
    RelationAttribute& attribute = entry.attribute;
    attribute.location = location;
    attribute.name = expect_string("attribute name string");
    cursor_.skip_space();
    const SourceLocation relation_location = cursor_.location();
    const std::string_view relation = cursor_.word();
    if (relation == "BU_SG_REL_") {
      attribute.object_type = AttributeObjectType::node_signal;
      attribute.node = expect_name("node name");
      cursor_.skip_space();
      const SourceLocation keyword_location = cursor_.location();
      if (cursor_.word() != "SG_") fail(keyword_location, "expected SG_ after the node name, found " + found());
      attribute.message_dbc_id = expect_message_id();
      attribute.signal = expect_name("signal name");
    } else if (relation == "BU_BO_REL_") {
      attribute.object_type = AttributeObjectType::node_message;
      attribute.node = expect_name("node name");
      attribute.message_dbc_id = expect_message_id();
    } else if (relation == "BU_EV_REL_") {
      attribute.object_type = AttributeObjectType::node_environment_variable;
      attribute.node = expect_name("node name");
      attribute.environment_variable = expect_name("environment variable name");
    } else {
      fail(relation_location, "expected BU_SG_REL_, BU_BO_REL_ or BU_EV_REL_, found " +
                                  (relation.empty() ? found() : quote_text(relation)));
    }
    entry.raw = expect_value("attribute value", true);
    end_statement("BA_REL_");
    file_.relation_values.push_back(std::move(entry));
  }

  void value_descriptions(SourceLocation location) {
    RawValueDescriptions entry;
    entry.location = location;
    cursor_.skip_space();
    if (is_digit(cursor_.peek())) {
      entry.message_id = expect_message_id();
      entry.name = expect_name("signal name");
    } else {
      entry.environment_variable = true;
      entry.name = expect_name("message id or environment variable name");
    }
    entry.entries = value_pairs("VAL_");
    file_.value_descriptions.push_back(std::move(entry));
  }

  void signal_value_type(SourceLocation location) {
    RawSignalValueType entry;
    entry.location = location;
    entry.message_id = expect_message_id();
    entry.signal = expect_name("signal name");
    cursor_.skip_space();
    cursor_.accept(':');
    entry.type = static_cast<std::uint32_t>(expect_unsigned("signal value type (0, 1 or 2)", 3));
    end_statement("SIG_VALTYPE_");
    file_.signal_value_types.push_back(std::move(entry));
  }

  void signal_group(SourceLocation location) {
    RawSignalGroup entry;
    entry.group.location = location;
    entry.message_id = expect_message_id();
    entry.group.name = expect_name("signal group name");
    entry.group.repetitions = static_cast<std::uint32_t>(expect_unsigned("repetitions", UINT32_MAX));
    expect(':', "after the repetitions");
    while (true) {
      cursor_.skip_space();
      if (cursor_.accept(',')) continue;
      const char c = cursor_.peek();
      if (cursor_.at_end() || c == ';' || is_keyword(cursor_.peek_word())) break;
      entry.group.signal_names.push_back(expect_name("signal name"));
    }
    end_statement("SIG_GROUP_");
    file_.signal_groups.push_back(std::move(entry));
  }

  void multiplex_values(SourceLocation location) {
    RawMultiplexValues entry;
    entry.location = location;
    entry.message_id = expect_message_id();
    entry.signal = expect_name("multiplexed signal name");
    entry.multiplexer = expect_name("multiplexer signal name");
    while (true) {
      MultiplexRange range;
      range.first = expect_unsigned("first multiplexer value of the range", UINT64_MAX);
      expect('-', "between the values of the range");
      range.last = expect_unsigned("last multiplexer value of the range", UINT64_MAX);
      if (range.last < range.first) {
        sink_.warning(DiagnosticCode::undefined_multiplexer, location,
                      "multiplexer range " + std::to_string(range.first) + "-" + std::to_string(range.last) +
                          " is empty (first above last)");
      } else {
        entry.ranges.push_back(range);
      }
      cursor_.skip_space();
      if (!cursor_.accept(',')) break;
    }
    end_statement("SG_MUL_VAL_");
    file_.multiplex_values.push_back(std::move(entry));
  }

  Cursor cursor_;
  DiagnosticSink& sink_;
  ParsedFile file_;
  std::string_view previous_;
};

}  // namespace

ParsedFile parse_statements(std::string_view text, DiagnosticSink& sink) { return StatementParser(text, sink).run(); }

void DiagnosticSink::warning(DiagnosticCode code, SourceLocation location, std::string message) {
  diagnostics_.push_back({Severity::warning, code, file_, location, std::move(message)});
}

void DiagnosticSink::error(DiagnosticCode code, SourceLocation location, std::string message) {
  ++errors_;
  diagnostics_.push_back({Severity::error, code, file_, location, std::move(message)});
}

std::vector<Diagnostic> DiagnosticSink::finish() {
  std::stable_sort(diagnostics_.begin(), diagnostics_.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return a.location.line != b.location.line ? a.location.line < b.location.line
                                              : a.location.column < b.location.column;
  });
  if (options_.warnings_as_errors) {
    for (Diagnostic& diagnostic : diagnostics_) {
      if (diagnostic.severity == Severity::warning) {
        diagnostic.severity = Severity::error;
        ++errors_;
      }
    }
  }
  return std::move(diagnostics_);
}

}  // namespace detail

std::size_t LoadResult::error_count() const noexcept {
  return static_cast<std::size_t>(std::count_if(diagnostics.begin(), diagnostics.end(),
                                                [](const Diagnostic& d) { return d.severity == Severity::error; }));
}

std::size_t LoadResult::warning_count() const noexcept { return diagnostics.size() - error_count(); }

LoadResult parse(std::string_view text, std::string_view file_name, const LoadOptions& options) {
  detail::DiagnosticSink sink(file_name, options);
  detail::ParsedFile parsed = detail::parse_statements(text, sink);
  // An empty file (or a wrong one that happens to parse) would otherwise load silently as a
  // database that decodes nothing.
  if (parsed.messages.empty() && sink.error_count() == 0) {
    sink.warning(DiagnosticCode::empty_database, {1, 1}, "the file defines no message (BO_); the database is empty");
  }
  Database database;
  if (sink.error_count() == 0) database = detail::DatabaseBuilder(sink).build(std::move(parsed));
  LoadResult result;
  result.diagnostics = sink.finish();  // counts promoted warnings as errors
  if (sink.error_count() == 0) result.database = std::move(database);
  return result;
}

LoadResult load_file(const std::filesystem::path& path, const LoadOptions& options) {
  const auto cannot_read = [&](std::string message) {
    LoadResult result;
    result.diagnostics.push_back(
        {Severity::error, DiagnosticCode::cannot_read_file, path.string(), {}, std::move(message)});
    return result;
  };
  std::string contents;
  try {
    contents = read_regular_file(path, max_dbc_file_bytes);
  } catch (const FileReadError& error) {
    return cannot_read(error.reason());
  }
  return parse(contents, path.string(), options);
}

}  // namespace hilemu::dbc
