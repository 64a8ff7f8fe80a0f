// Documents written as JSON and YAML (estimation/io/json_emit.h): a
// string that looks like a number, a boolean or null stays a string in both,
// numbers stay numbers, and the JSON is valid JSON (checked by reading it
// back strictly, duplicate keys and all).
#include "estimation/io/json_emit.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/io/yaml_reader.h"

namespace activecal {
namespace {

// Strings that a plain emitter writes as something else.
const std::vector<std::string> kTrickyStrings = {
    "0x1A", "1e5", "00012", "1234567890123456", "0123456789abcdef", "true", "False", "null", "~",
    "yes",  "-1",  ".5",    "1_000",            "",                 "a\nb\"c\\", "caf\xc3\xa9"};

YAML::Node Document() {
  YAML::Node doc;
  doc["format"] = StringNode("activecal-test/1");
  YAML::Node strings(YAML::NodeType::Sequence);
  for (const std::string& s : kTrickyStrings) strings.push_back(StringNode(s));
  doc["strings"] = strings;
  doc["int"] = 42;
  doc["negative"] = -7;
  doc["double"] = 0.1;
  doc["tiny"] = 1e-300;
  doc["flag"] = true;
  doc["nan"] = std::numeric_limits<double>::quiet_NaN();
  YAML::Node keyed;
  keyed[StringNode("1e5")] = 1;
  keyed[StringNode("true")] = 2;
  doc["keyed"] = keyed;
  return doc;
}

void ExpectReadsBack(const std::string& text, const std::string& file) {
  const StatusOr<bool> ok = yaml::Guarded<bool>(file, [&]() {
    const yaml::Node root(yaml::ParseText(text, file), "");
    EXPECT_EQ(root.Required("format").String(), "activecal-test/1");
    const yaml::Node strings = root.Required("strings");
    EXPECT_EQ(strings.Size(), kTrickyStrings.size());
    for (size_t i = 0; i < kTrickyStrings.size(); ++i) {
      // Quoted: a string to every reader (yaml-cpp tags it "!").
      EXPECT_EQ(strings[i].yaml().Tag(), "!") << file << ": " << kTrickyStrings[i];
      EXPECT_EQ(strings[i].String(), kTrickyStrings[i]) << file;
    }
    EXPECT_EQ(root.Required("int").Integer(), 42);
    EXPECT_EQ(root.Required("negative").Integer(), -7);
    EXPECT_EQ(root.Required("double").Number(), 0.1);
    EXPECT_EQ(root.Required("tiny").Number(), 1e-300);
    EXPECT_TRUE(root.Required("flag").Bool());
    EXPECT_EQ(root.Required("nan").yaml().Tag(), "!");  // JSON has no NaN: a string
    EXPECT_EQ(root.Required("keyed").Required("1e5").Integer(), 1);
    EXPECT_EQ(root.Required("keyed").Required("true").Integer(), 2);
    return true;
  });
  EXPECT_TRUE(ok.ok()) << ok.message() << "\n" << text;
}

TEST(JsonEmit, StringsStayStringsInJson) {
  const std::string json = ToJson(Document());
  ExpectReadsBack(json, "doc.json");
  EXPECT_NE(json.find("\"1234567890123456\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"int\": 42"), std::string::npos) << json;
}

TEST(JsonEmit, StringsStayStringsInYaml) {
  const std::string yaml = ToYaml(Document());
  ExpectReadsBack(yaml, "doc.yaml");
  EXPECT_NE(yaml.find("int: 42"), std::string::npos) << yaml;
}

TEST(JsonEmit, OnlyJsonNumbersAreBare) {
  for (const char* bare : {"0", "-0", "12", "1.5", "-2e-5", "1E+3", "true", "false", "null"}) {
    EXPECT_TRUE(IsBareScalar(YAML::Node(bare))) << bare;
  }
  for (const char* quoted : {"00012", "0x1A", ".5", "5.", "+1", "1e", "nan", ".inf", "inf", "True", "~", ""}) {
    EXPECT_FALSE(IsBareScalar(YAML::Node(quoted))) << quoted;
  }
  EXPECT_FALSE(IsBareScalar(StringNode("12")));
}

}  // namespace
}  // namespace activecal
