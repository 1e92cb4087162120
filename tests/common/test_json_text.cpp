// The raw-text checks every JSON input goes through before a parser sees it (issue 19): the
// nesting limit at its boundary, brackets inside strings, the size limit, and the short quote a
// parse error gives instead of the rest of the file.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "common/config.hpp"
#include "common/json_text.hpp"
#include "test_support.hpp"

using wovenform::common::check_json_limits;
using wovenform::common::excerpt_at;
using wovenform::common::json_max_depth;
using wovenform::testing::message_of;

namespace {
std::string nested(int n) { return std::string(n, '[') + std::string(n, ']'); }
}  // namespace

TEST(JsonText, NestingUpToTheLimitPassesOneMoreIsRefusedWithItsPlace) {
  EXPECT_NO_THROW(check_json_limits(nested(json_max_depth), "f.json"));
  const std::string doc = "{\n  \"a\": " + nested(json_max_depth + 1) + "\n}";
  const std::string msg = message_of([&] { check_json_limits(doc, "f.json"); });
  // the 65th bracket: line 2, after `  "a": ` and 63 more brackets
  EXPECT_EQ(msg.rfind("f.json: line 2, column " + std::to_string(7 + json_max_depth) +
                          ": nesting deeper than 64",
                      0),
            0u)
      << msg;
}

TEST(JsonText, BracketsInsideStringsDoNotCount) {
  // escaped quotes do not end the string: the brackets after them are still inside it
  const std::string doc =
      "{\"d\": \"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') + "\"}";
  EXPECT_NO_THROW(check_json_limits(doc, "f.json"));
  EXPECT_NO_THROW(check_json_limits("[\"\\\\\"," + nested(json_max_depth - 1) + "]", "f.json"));
}

TEST(JsonText, UnbalancedClosersLeaveTheReportToTheParser) {
  EXPECT_NO_THROW(check_json_limits(std::string(1000, ']') + nested(json_max_depth), "f.json"));
}

TEST(JsonText, TheQuoteIsShortAndMarksThePlace) {
  const std::string line =
      "{\"material\": {\"E1_MPa\": 12000, \"G_MPa\": 1.2, \"friction\": oops, \"q\": 2}}";
  const std::size_t at = line.find("oops");
  const std::string q = excerpt_at(line, at);
  EXPECT_NE(q.find("<-- here"), std::string::npos) << q;
  EXPECT_NE(q.find("\\\"friction\\\": \" <-- here, then \"oops"), std::string::npos) << q;
  EXPECT_LT(q.size(), 110u) << q;
  EXPECT_EQ(excerpt_at("ab\x01", 3), "near \"ab\\x01\" <-- here");
}

TEST(JsonText, ParseErrorsGiveLineColumnAndAQuoteNeverTheRestOfTheFile) {
  wovenform::testing::TempDir d("wovenform_test_json_text");
  // an unterminated string: the parser's "last read" token is everything to the end
  const std::string text = "{\n  \"description\": \"" + std::string(5000, 'x');
  std::ofstream(d / "cut.json") << text;
  const std::string msg =
      message_of([&] { (void)wovenform::common::parse_json_file(d / "cut.json"); });
  EXPECT_EQ(msg.rfind(d / "cut.json" + ": line 2, column ", 0), 0u) << msg;
  EXPECT_NE(msg.find("missing closing quote"), std::string::npos) << msg;
  EXPECT_NE(msg.find("<-- here"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("last read"), std::string::npos) << msg;
  EXPECT_LT(msg.size(), 300u) << msg;
}

TEST(JsonText, NumbersPastADoubleAreBadInputAtTheirPlace) {
  wovenform::testing::TempDir d("wovenform_test_json_text");
  std::ofstream(d / "big.json") << "{\"a\": 1,\n \"b\": 1e400}";
  const std::string msg =
      message_of([&] { (void)wovenform::common::parse_json_file(d / "big.json"); });
  EXPECT_EQ(msg.rfind(d / "big.json" + ": line 2, column 7: number overflow", 0), 0u) << msg;
}

TEST(JsonText, FilesPastTheSizeLimitAreRefusedUnread) {
  wovenform::testing::TempDir d("wovenform_test_json_text");
  {
    std::ofstream out(d / "big.json");
    out << "[" << std::string(wovenform::common::json_max_bytes, ' ') << "]";
  }
  const std::string msg =
      message_of([&] { (void)wovenform::common::read_json_text(d / "big.json"); });
  EXPECT_NE(msg.find("bytes, expected a JSON input of at most 16777216 bytes"), std::string::npos)
      << msg;
  // a device that never ends is read only to the limit
  const std::string dev = message_of([] { (void)wovenform::common::read_json_text("/dev/zero"); });
  EXPECT_EQ(dev.rfind("/dev/zero: more than 16777216 bytes", 0), 0u) << dev;
}
