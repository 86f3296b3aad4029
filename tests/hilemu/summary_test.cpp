// The exit summary renders the same fields as text and as JSON, built once (hil/summary.hpp).

#include "hil/summary.hpp"

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace hilemu::hil {
namespace {

Summary example() {
  Summary summary("", "hilemu replay");
  summary.count("ticks", "ticks", 60001)
      .quantity("step_ms", "step", 1.0, "ms")
      .count("frames_received", "frames received", 18001);
  SummarySection& bus = summary.section("bus", "bus");
  bus.count("frames_sent", "frames sent", 12).text("link_state", "link", "up");
  bus.section("events", "events").count("error frame", "error frame", 3);
  summary.section("check", "check")
      .count("compared", "frames compared", 6000)
      .count("differing", "differing", 0)
      .verdict("verdict", "identical to the recording");
  return summary;
}

// Every field of `section` is in `json` under its key and in `text` with its rendered words.
void expect_same_fields(const SummarySection& section, const nlohmann::json& json, const std::string& text) {
  for (const SummaryField& field : section.fields()) {
    ASSERT_TRUE(json.contains(field.key)) << field.key << " missing from the JSON";
    EXPECT_NE(text.find(field.label), std::string::npos) << field.label << " missing from the text";
  }
  for (const SummarySection& child : section.sections()) {
    ASSERT_TRUE(json.contains(child.key())) << child.key() << " missing from the JSON";
    EXPECT_NE(text.find(child.title() + ":"), std::string::npos) << child.title() << " missing from the text";
    expect_same_fields(child, json[child.key()], text);
  }
}

TEST(Summary, TextAndJsonCarryTheSameFields) {
  const Summary summary = example();
  const nlohmann::json json = nlohmann::json::parse(summary.render_json());
  expect_same_fields(summary, json, summary.render_text());
  EXPECT_EQ(json.size(), 5U) << "3 fields and 2 sections at the top level: " << json.dump();
  EXPECT_EQ(json["bus"]["events"]["error frame"], 3);
  EXPECT_EQ(json["check"]["verdict"], "identical to the recording");
  EXPECT_EQ(json["step_ms"], 1.0);
}

TEST(Summary, TextIsOneLinePerSectionCountsBeforeTheirWordsAndTheVerdictLast) {
  EXPECT_EQ(example().render_text(),
            "hilemu replay: 60001 ticks, step 1 ms, 18001 frames received\n"
            "bus: 12 frames sent, link up\n"
            "  events: 3 error frame\n"
            "check: 6000 frames compared, 0 differing: identical to the recording\n");
}

// A text from an input (a marker's, sent over the control API) cannot write to the terminal: its
// control characters are shown as \xHH, and a newline cannot break the one line per section.
TEST(Summary, ControlCharactersOfATextAreShownNotWritten) {
  Summary summary("", "hilemu replay");
  summary.section("con\ntrol", "con\ntrol").text("marker_1", "marker", "tick 5: \x1b[31mRED\x1b[0m\nnext\x7f");
  EXPECT_EQ(summary.render_text(), "hilemu replay:\ncon\\x0atrol: marker tick 5: \\x1b[31mRED\\x1b[0m\\x0anext\\x7f\n");
  EXPECT_EQ(nlohmann::json::parse(summary.render_json())["con\ntrol"]["marker_1"],
            "tick 5: \x1b[31mRED\x1b[0m\nnext\x7f")
      << "JSON escapes on its own";
}

}  // namespace
}  // namespace hilemu::hil
