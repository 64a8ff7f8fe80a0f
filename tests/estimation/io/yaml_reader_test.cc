// The YAML reading layer's strictness (estimation/io/yaml_reader.h):
// a key given twice, a second document, alias expansion beyond its limit,
// non-decimal numbers, YAML 1.1 booleans and tagged scalars are refused
// with the key path and the reason, in one line, quickly.
#include "estimation/io/yaml_reader.h"

#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "estimation/io/json_emit.h"

namespace activecal {
namespace {

// Parses `text` as FILE (its extension picks YAML or JSON) and runs `read`
// on the root; the status of it all.
template <typename Read>
Status Parse(const std::string& text, Read read, const std::string& file = "t.yaml") {
  const StatusOr<bool> done = yaml::Guarded<bool>(file, [&]() {
    read(yaml::Node(yaml::ParseText(text, file), ""));
    return true;
  });
  return done.ok() ? Status::Ok() : done.status();
}

Status ParseOnly(const std::string& text, const std::string& file = "t.yaml") {
  return Parse(text, [](const yaml::Node&) {}, file);
}

void ExpectError(const Status& s, const std::string& expected) {
  ASSERT_FALSE(s.ok()) << "expected: " << expected;
  EXPECT_NE(s.message().find(expected), std::string::npos) << s.message();
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
}

TEST(YamlReader, DuplicateKeysAreRefusedWithTheirPathAndLines) {
  ExpectError(ParseOnly("a: 1\nb: 2\na: 3\n"), "t.yaml: a: duplicate key (at lines 1 and 3)");
  ExpectError(ParseOnly("camera:\n  focal_length: 1\n  scale_x: 1\n  focal_length: 2\n"),
              "camera.focal_length: duplicate key");
  ExpectError(ParseOnly("observations:\n  - {station: 0, station: 1}\n"), "observations[0].station: duplicate key");
  ExpectError(ParseOnly("{\"a\": {\"b\": 1, \"b\": 2}}", "t.json"), "t.json: a.b: duplicate key");
  // The same key in two mappings is no duplicate.
  EXPECT_TRUE(ParseOnly("a: {x: 1}\nb: {x: 2}\nc: [{x: 1}, {x: 2}]\n").ok());
}

TEST(YamlReader, ASecondDocumentIsRefused) {
  ExpectError(ParseOnly("a: 1\n---\na: 2\n"), "more than one YAML document (a second one starts at line 2)");
  EXPECT_TRUE(ParseOnly("---\na: 1\n...\n").ok());
}

// Nested aliases: each level refers ten times to the one below, so k levels
// expand to 10^k nodes from a few hundred bytes.
std::string AliasBomb(int levels) {
  std::string text = "l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i <= levels; ++i) {
    text += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *l" : "*l") + std::to_string(i - 1);
    text += "]\n";
  }
  return text;
}

TEST(YamlReader, AliasExpansionIsBoundedAndRefusedAtOnce) {
  // 10^4 nodes: within the limit, read as written.
  EXPECT_TRUE(ParseOnly(AliasBomb(3)).ok());
  // 10^9 nodes from 500 bytes: refused before a node is built.
  constexpr double kMaxSeconds = 1.0;
  const auto start = std::chrono::steady_clock::now();
  const Status s = ParseOnly(AliasBomb(9));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), kMaxSeconds);
  ExpectError(s, "aliases expand to more than 100000 nodes");
}

// Files of 64 KiB or more are parsed on two threads (the tree beside the
// event pass): the pass's refusals still stand, a syntax error is still
// named at its line, and an accepted file reads the same.
TEST(YamlReader, LargeFilesAreCheckedAsSmallOnes) {
  std::string body = "points:\n";
  for (int i = 0; i < 4000; ++i) body += "  - {id: " + std::to_string(i) + ", uv: [1.25, 2.5]}\n";
  ASSERT_GT(body.size(), 64u * 1024u);
  const int lines = 4001;
  ExpectError(ParseOnly(body + "name: a\nname: b\n"), "name: duplicate key (at lines " + std::to_string(lines + 1) +
                                                         " and " + std::to_string(lines + 2) + ")");
  ExpectError(ParseOnly(body + "---\na: 1\n"), "more than one YAML document");
  ExpectError(ParseOnly(body + "bad: [1, 2\n"), "malformed YAML at line");
  ExpectError(ParseOnly(AliasBomb(8) + body), "aliases expand to more than");
  const Status read = Parse(body + "name: a\n", [](const yaml::Node& root) {
    EXPECT_EQ(root.Required("points").Size(), 4000u);
    EXPECT_EQ(root.Required("points")[3999].Required("id").Integer(), 3999);
    EXPECT_EQ(root.Required("points")[17].Required("uv").Vector2(), Eigen::Vector2d(1.25, 2.5));
    EXPECT_EQ(root.Required("name").String(), "a");
  });
  EXPECT_TRUE(read.ok()) << read.message();
}

// Files of 256 KiB or more whose bulk is one top-level block list are built
// in two halves (the list split at an item): the tree is the one the whole
// text gives, whatever the list's indentation, comments or flow items, and
// texts it cannot split exactly (anchors, tags, another document) are read
// whole.
TEST(YamlReader, ASplitLargeListReadsAsTheWholeText) {
  const auto dataset_like = [](const std::string& indent, int items) {
    std::string t = "format: activecal-dataset/1\nname: \"big\"\ncamera:\n  image_size: [1920, 1200]\n";
    t += "observations: # the bulk\n";
    for (int i = 0; i < items; ++i) {
      t += indent + "- station: " + std::to_string(i % 3) + "\n";
      if (i % 7 == 0) t += "# a comment at column 0\n\n";
      t += indent + "  points:\n";
      for (int k = 0; k < 4; ++k) t += indent + "    - {id: " + std::to_string(k) + ", uv: [1.5, 2.25]}\n";
      t += indent + "  joints: [0.1,\n" + indent + "    0.2, 0.3]\n";
    }
    return t + "stations:\n  - [0, 0, 0]\n  - [1, 0, 0.5]\nrobot: {base: planar}\n";
  };
  for (const std::string& indent : {std::string(""), std::string("  ")}) {
    const std::string text = dataset_like(indent, 1500);
    ASSERT_GT(text.size(), 256u * 1024u);
    const YAML::Node whole = YAML::Load(text);
    const StatusOr<bool> same = yaml::Guarded<bool>("t.yaml", [&] {
      const YAML::Node split = yaml::ParseText(text, "t.yaml");
      EXPECT_EQ(ToJson(split), ToJson(whole));
      EXPECT_EQ(split["observations"].size(), 1500u);
      return true;
    });
    EXPECT_TRUE(same.ok()) << same.message();
  }
  // Anchors and aliases, tags, a second document: read whole, refused as before.
  const std::string base = dataset_like("  ", 1500);
  const std::string anchored = base + "extra: &a [1, 2]\nagain: *a\n";
  EXPECT_TRUE(ParseOnly(anchored).ok());
  const StatusOr<bool> tagged = yaml::Guarded<bool>("t.yaml", [&] {
    EXPECT_EQ(yaml::ParseText(base + "tag: !!str 5\n", "t.yaml")["tag"].Tag(), "tag:yaml.org,2002:str");
    return true;
  });
  EXPECT_TRUE(tagged.ok());
  ExpectError(ParseOnly(base + "---\nb: 1\n"), "more than one YAML document");
  ExpectError(ParseOnly(base + "observations: []\n"), "observations: duplicate key");
  ExpectError(ParseOnly(base + "bad: [1, 2\n"), "malformed YAML at line");
}

TEST(YamlReader, IntegersAndNumbersAreDecimal) {
  const auto integer = [](const std::string& text) {
    return Parse(text, [](const yaml::Node& root) { root.Required("v").Integer(); });
  };
  const auto number = [](const std::string& text) {
    return Parse(text, [](const yaml::Node& root) { root.Required("v").Number(); });
  };
  EXPECT_TRUE(integer("v: 640\n").ok());
  EXPECT_TRUE(integer("v: -3\n").ok());
  ExpectError(integer("v: 0640\n"), "v: a leading zero is ambiguous");
  ExpectError(integer("v: 0x1A\n"), "v: not an integer: '0x1A'");
  ExpectError(integer("v: 0o17\n"), "v: not an integer");
  ExpectError(integer("v: 1_000\n"), "v: not an integer");
  ExpectError(integer("v: 2e9\n"), "v: not an integer");
  ExpectError(integer("v: 3000000000\n"), "v: integer out of range");
  ExpectError(integer("v: \"5\"\n"), "v: expected an integer, got the string '5'");
  ExpectError(integer("v: !!str 5\n"), "v: expected an integer, got '5' tagged");
  EXPECT_TRUE(number("v: 1e-5\n").ok());
  EXPECT_TRUE(number("v: .5\n").ok());
  ExpectError(number("v: 0x1p3\n"), "v: not a number");
  ExpectError(number("v: 00.5\n"), "v: a leading zero is ambiguous");
  ExpectError(number("v: .nan\n"), "v: NaN is not allowed");
  ExpectError(number("v: -.inf\n"), "v: Inf is not allowed");
  ExpectError(number("{\"v\": Infinity}"), "v: Inf is not allowed");
  ExpectError(number("v: 1e999\n"), "v: number out of range of a double");
}

TEST(YamlReader, BooleansAreTrueOrFalse) {
  const auto boolean = [](const std::string& text) {
    return Parse(text, [](const yaml::Node& root) { root.Required("v").Bool(); });
  };
  EXPECT_TRUE(boolean("v: true\n").ok());
  EXPECT_TRUE(boolean("v: False\n").ok());
  for (const char* yaml11 : {"yes", "no", "on", "off", "y", "n"}) {
    ExpectError(boolean(std::string("v: ") + yaml11 + "\n"), "v: expected true or false");
  }
}

TEST(YamlReader, ParserMessagesAreOneLineOfPrintableText) {
  const Status s = ParseOnly(std::string("a: [1, 2\n\x01\xfe\xff: }\n", 15));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("malformed YAML"), std::string::npos) << s.message();
  for (char c : s.message()) {
    EXPECT_TRUE(c >= 0x20 && c != 0x7f) << "byte " << int(static_cast<unsigned char>(c)) << " in " << s.message();
  }
}

}  // namespace
}  // namespace activecal
