// Strict decimal numbers (estimation/io/strict_number.h): what YAML 1.2
// and JSON read as decimal numbers is read to the same double; what a YAML
// 1.1 reader would take for octal, hex or sexagesimal, and what is not a
// number, is refused with its reason.
#include "estimation/io/strict_number.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace activecal {
namespace {

TEST(StrictNumber, DecimalSpellingsReadExactly) {
  const std::vector<std::pair<std::string, double>> cases = {
      {"0", 0.0},       {"-0", -0.0},      {"640", 640.0},     {"+1.5", 1.5},      {"-2.25", -2.25},
      {"1e5", 1e5},     {"1E-5", 1e-5},    {"9.9e-6", 9.9e-6}, {"5.", 5.0},        {".5", 0.5},
      {"-.5e1", -5.0},  {"0.1", 0.1},      {"1e-400", 0.0},    {"1.7976931348623157e308", 1.7976931348623157e308}};
  for (const auto& [text, expected] : cases) {
    double v = -1.0;
    ASSERT_EQ(ParseDecimalNumber(text, &v), NumberSyntax::kOk) << text;
    EXPECT_EQ(v, expected) << text;  // the same double, to the bit
  }
}

TEST(StrictNumber, AmbiguousAndNonDecimalSpellingsAreRefused) {
  const std::vector<std::pair<std::string, NumberSyntax>> cases = {
      {"0640", NumberSyntax::kLeadingZero}, {"00.5", NumberSyntax::kLeadingZero},
      {"-007", NumberSyntax::kLeadingZero}, {"0x1A", NumberSyntax::kNotANumber},
      {"0o17", NumberSyntax::kNotANumber},  {"1_000", NumberSyntax::kNotANumber},
      {"1:20", NumberSyntax::kNotANumber},  {"0x1p3", NumberSyntax::kNotANumber},
      {"e", NumberSyntax::kNotANumber},     {"1e", NumberSyntax::kNotANumber},
      {".", NumberSyntax::kNotANumber},     {"", NumberSyntax::kNotANumber},
      {" 1", NumberSyntax::kNotANumber},    {"1 ", NumberSyntax::kNotANumber},
      {"1,5", NumberSyntax::kNotANumber},   {"--1", NumberSyntax::kNotANumber},
      {"1e999", NumberSyntax::kOutOfRange}, {"-1e999", NumberSyntax::kOutOfRange},
      {".nan", NumberSyntax::kNaN},         {"NaN", NumberSyntax::kNaN},
      {".inf", NumberSyntax::kInf},         {"-.Inf", NumberSyntax::kInf},
      {"Infinity", NumberSyntax::kInf},     {"-infinity", NumberSyntax::kInf},
  };
  for (const auto& [text, expected] : cases) {
    double v = 123.0;
    EXPECT_EQ(ParseDecimalNumber(text, &v), expected) << text;
    EXPECT_EQ(v, 123.0) << text;  // untouched
  }
}

TEST(StrictNumber, IntegersAreDecimalAndInRange) {
  int64_t v = 0;
  EXPECT_EQ(ParseDecimalInteger("640", &v), NumberSyntax::kOk);
  EXPECT_EQ(v, 640);
  EXPECT_EQ(ParseDecimalInteger("-9223372036854775808", &v), NumberSyntax::kOk);
  EXPECT_EQ(v, INT64_MIN);
  EXPECT_EQ(ParseDecimalInteger("9223372036854775808", &v), NumberSyntax::kOutOfRange);
  EXPECT_EQ(ParseDecimalInteger("99999999999999999999999", &v), NumberSyntax::kOutOfRange);
  EXPECT_EQ(ParseDecimalInteger("0640", &v), NumberSyntax::kLeadingZero);
  EXPECT_EQ(ParseDecimalInteger("0x10", &v), NumberSyntax::kNotANumber);
  EXPECT_EQ(ParseDecimalInteger("1.0", &v), NumberSyntax::kNotANumber);
  EXPECT_EQ(ParseDecimalInteger("2e9", &v), NumberSyntax::kNotANumber);
}

TEST(StrictNumber, MessagesAreOneLineWhateverTheBytes) {
  const std::string bytes = std::string("1\n2\x01\xff", 5) + std::string(200, '9');
  const std::string message = NumberSyntaxMessage(NumberSyntax::kNotANumber, bytes, "number");
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.find('\x01'), std::string::npos) << message;
  EXPECT_EQ(message.find('\xff'), std::string::npos) << message;
  EXPECT_LT(message.size(), 100u) << message;
  EXPECT_EQ(PrintableValue("caf\xc3\xa9"), "caf\xc3\xa9");  // valid UTF-8 stays
  EXPECT_EQ(PrintableValue("a\xc3"), "a?");                // a cut sequence does not
}

// report.md: a dataset's names render as written, never as markup, and
// the file stays valid UTF-8.
TEST(StrictNumber, MarkdownTextIsInert) {
  EXPECT_EQ(MarkdownText("images/000.png"), "images/000.png");
  EXPECT_EQ(MarkdownText("<script>x</script>"), "\\<script\\>x\\</script\\>");
  EXPECT_EQ(MarkdownText("[a](http://x)"), "\\[a\\](http://x)");
  EXPECT_EQ(MarkdownText("a|b`c*d_e#f&g"), "a\\|b\\`c\\*d\\_e\\#f&amp;g");
  EXPECT_EQ(MarkdownText("two\nlines\r\x01"), "two lines ?");
  EXPECT_EQ(MarkdownText("caf\xc3\xa9 \xff\x85"), "caf\xc3\xa9 ??");  // UTF-8 kept, stray bytes not
  EXPECT_EQ(MarkdownCode("a`b\nc"), "a?b c");
  EXPECT_EQ(ValidUtf8("caf\xc3\xa9\n\x85\xa0!"), "caf\xc3\xa9\n?" "?!");
}

}  // namespace
}  // namespace activecal
