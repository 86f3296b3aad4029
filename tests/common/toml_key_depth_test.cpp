// The depth of a TOML file's keys, checked before toml++ parses it (common/toml_key_depth.hpp): a
// 40 000-segment dotted key crashed every loader with a stack overflow inside the parser.

#include "common/toml_key_depth.hpp"

#include <string>

#include <gtest/gtest.h>

namespace hilemu::common {
namespace {

std::string dotted(std::size_t segments) {
  std::string key = "a";
  for (std::size_t index = 1; index < segments; ++index) key += ".a";
  return key;
}

TEST(TomlKeyDepth, AKeyOrHeaderDeeperThanTheLimitIsFoundAtItsLineAndColumn) {
  EXPECT_FALSE(find_deep_toml_key("[powertrain.combustion]\ngear_ratios = [3.45, 2.1]\n" + dotted(64) + " = 1\n"));
  const auto key = find_deep_toml_key("x = 1\n  " + dotted(65) + " = 1\n");
  ASSERT_TRUE(key);
  EXPECT_EQ(key->line, 2U);
  EXPECT_EQ(key->column, 3U);
  const auto header = find_deep_toml_key("# c\n\n[" + dotted(40000) + "]\n");
  ASSERT_TRUE(header);
  EXPECT_EQ(header->line, 3U);
  EXPECT_EQ(header->column, 1U);
  EXPECT_TRUE(find_deep_toml_key("[[" + dotted(100) + "]]\r\n"));
}

// Dots that are no key's: in values, quoted keys, comments, multi-line arrays of numbers (an engine
// map's rows of a hundred decimals) and multi-line strings.
TEST(TomlKeyDepth, DotsOfValuesQuotedKeysCommentsAndMultiLineValuesAreNotSegments) {
  std::string row;
  for (int index = 0; index < 100; ++index) row += "1.5, ";
  EXPECT_FALSE(find_deep_toml_key("map = [\n  [" + row + "],\n  " + row + "\n]\nnext = 2\n"));
  EXPECT_FALSE(find_deep_toml_key("x = \"" + dotted(100) + "\"\n"));
  EXPECT_FALSE(find_deep_toml_key("\"" + dotted(100) + "\" = 1\n'" + dotted(100) + "' = 2\n"));
  EXPECT_FALSE(find_deep_toml_key("# " + dotted(100) + "\nx = 1 # " + dotted(100) + "\n"));
  EXPECT_FALSE(find_deep_toml_key("text = \"\"\"\n" + dotted(100) + "\n\"\"\"\nraw = '''\n" + dotted(100) + "\n'''\n"));
  // After the array and the strings, keys are counted again.
  const auto after = find_deep_toml_key("map = [\n" + row + "]\ns = '''x\n" + dotted(99) + "'''\n" + dotted(70) + "=1");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->line, 5U);
}

}  // namespace
}  // namespace hilemu::common
