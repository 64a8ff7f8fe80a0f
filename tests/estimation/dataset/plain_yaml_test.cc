// The plain YAML reader (estimation/io/plain_yaml.h) against yaml-cpp:
// whatever it accepts, yaml-cpp reads to the same tree (types, scalars,
// quoting, key order) and accepts through the event pass; what it does not
// understand it declines. Checked on the bundled datasets and scenarios, on
// hand-written cases, and on thousands of random one-character edits of a
// dataset (fixed seed). Then yaml::Node reads a plain tree as it reads
// yaml-cpp's: the same values and the same messages.
#include "estimation/io/plain_yaml.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/io/json_emit.h"
#include "estimation/io/yaml_reader.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

// Where two trees differ ("" when they are the same).
std::string Difference(const YAML::Node& a, const YAML::Node& b, const std::string& at = "root") {
  if (a.Type() != b.Type()) return at + ": type " + std::to_string(a.Type()) + " vs " + std::to_string(b.Type());
  if ((a.IsSequence() || a.IsMap()) && (a.Tag() != b.Tag() || a.Style() != b.Style())) {
    return at + ": tag or style differs ('" + a.Tag() + "' vs '" + b.Tag() + "')";
  }
  switch (a.Type()) {
    case YAML::NodeType::Scalar:
      if (a.Scalar() != b.Scalar()) return at + ": '" + a.Scalar() + "' vs '" + b.Scalar() + "'";
      if ((a.Tag() == "!") != (b.Tag() == "!")) return at + ": quoted differs";
      if (b.Tag() != "!" && b.Tag() != "?") return at + ": yaml-cpp tag " + b.Tag();
      return "";
    case YAML::NodeType::Sequence:
      if (a.size() != b.size()) return at + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " items";
      for (size_t i = 0; i < a.size(); ++i) {
        const std::string d = Difference(a[i], b[i], at + "[" + std::to_string(i) + "]");
        if (!d.empty()) return d;
      }
      return "";
    case YAML::NodeType::Map: {
      if (a.size() != b.size()) return at + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " keys";
      auto ia = a.begin();
      auto ib = b.begin();
      for (; ia != a.end() && ib != b.end(); ++ia, ++ib) {
        std::string d = Difference(ia->first, ib->first, at + " key");
        if (d.empty()) d = Difference(ia->second, ib->second, at + "." + ia->first.Scalar());
        if (!d.empty()) return d;
      }
      return "";
    }
    default:
      return "";
  }
}

// "" when the plain reader declines `text` or agrees with yaml-cpp on it;
// else what is wrong.
std::string Disagreement(const std::string& text) {
  const std::optional<yaml::PlainTree> tree = yaml::ParsePlain(text);
  if (!tree) return "";
  YAML::Node reference;
  try {
    reference = yaml::ParseText(text, "t.yaml");  // the event pass's checks, then yaml-cpp's tree
  } catch (const yaml::ParseError& e) {
    return "accepted what the yaml-cpp path refuses (" + e.reason + ")";
  } catch (const std::exception& e) {
    return std::string("accepted what yaml-cpp refuses (") + e.what() + ")";
  }
  return Difference(yaml::ToYamlCpp(*tree, 0), reference);
}

std::string FileText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<fs::path> BundledFiles() {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(ACTIVECAL_SOURCE_DIR "/datasets")) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".yaml" || ext == ".json")) out.push_back(e.path());
  }
  return out;
}

TEST(PlainYaml, EveryBundledFileIsReadAsYamlCppReadsIt) {
  const std::vector<fs::path> files = BundledFiles();
  ASSERT_GE(files.size(), 8u);
  for (const fs::path& p : files) {
    const std::string text = FileText(p);
    EXPECT_EQ(Disagreement(text), "") << p;
    // Our writer's files are all in the subset (a hand-written scenario
    // may not be: box.yaml's flow lists span lines).
    const std::string name = p.filename().string();
    if (name == "dataset.yaml" || name == "ground_truth.yaml") {
      EXPECT_TRUE(yaml::ParsePlain(text).has_value()) << p;
    }
  }
}

TEST(PlainYaml, HandWrittenCasesAgreeWithYamlCpp) {
  const std::vector<std::string> accepted = {
      "a: 1\n",
      "a: 1\nb: [1, 2, 3]\nc: {x: 1, y: -2.5e-3}\n",
      "# head\na:   x y z   # trailing\nb: 'it''s'\nc: \"q\\\"\\\\\\/\\n\"\n",
      "list:\n- 1\n- two\n-\n- [3]\nnext: ~\n",
      "list:\n  - id: 0\n    uv: [1, 2]\n  - id: 1\n    uv: [3, 4]\n",
      "a:\nb: null\nc: Null\nd: NULL\ne: 'null'\nf: \"~\"\n",
      "a:\n  b:\n    c:\n      - - 1\n",  // declined ("- - 1"), see below; here only agreement
      "{\"a\": [1, 2, {\"b\": \"c\"}], \"d\": true, \"e\": null}\n",
      "{\n  \"a\": [\n    1,\n    2\n  ],\n  \"b\": {}\n}\n",
      "a: []\nb: {}\nc: [[], [[1]]]\n",
      "a: http://x.org/y\nb: C:/images/x.png\nc: -0.5\nd: a#b\n",
      "- a\n- b: 1\n  c: 2\n-   d: 3\n",
      "a: 'x'   # c\nb: \"y\"\n",
      "  a: 1\n  b: 2\n",
      "a: \"x\\ny\"\nb: 'it''s'\nc: last",  // escapes resolved; no newline at the end
  };
  for (const std::string& t : accepted) EXPECT_EQ(Disagreement(t), "") << t;
  for (size_t i : {0, 1, 2, 3, 4, 5, 7, 8, 9, 10, 11, 12, 13, 14}) {
    EXPECT_TRUE(yaml::ParsePlain(accepted[i]).has_value()) << accepted[i];
  }
}

TEST(PlainYaml, WhatItDoesNotUnderstandIsDeclined) {
  const std::vector<std::string> declined = {
      "a: &x 1\nb: *x\n",          // anchors, aliases
      "a: !!str 1\n",              // tags
      "%YAML 1.2\n---\na: 1\n",    // directives
      "---\na: 1\n",               // document markers
      "a: 1\n---\na: 2\n",         // two documents
      "a: |\n  text\n",            // block scalars
      "a: >\n  text\n",
      "a: one\n  two\n",           // a multi-line plain scalar
      "a: \"one\n  two\"\n",       // a multi-line quoted one
      "a: 1\na: 2\n",              // a key given twice
      "a: {x: 1, x: 2}\n",
      "? a\n: 1\n",                // a complex key
      "a: [1, 2,]\n",              // a trailing comma
      "a: [1, , 2]\n",             // an empty entry
      "a: {x: }\n",                // an empty flow value
      "a:\tb\n",                   // a tab
      "a: 1\r\n",                  // a carriage return
      "a: caf\xc3\xa9\n",          // bytes beyond ASCII
      "# only a comment\n",        // a null document
      "just a scalar\n",
      "a: b: c\n",                 // a colon in a plain scalar
      "a: [1, 2\n  , 3]\n",        // a flow collection over lines in block context
      "a: 1\n - b\n",              // a deeper line after a value
      "a:\n  - 1\n  b: 2\n",       // a key where a list goes on
      "- - 1\n",                   // a list in a list on one line
      "a: \"\\x41\"\n",            // an escape left to yaml-cpp
      "a: [x y]\n",                // a space in a flow scalar
      "null: 1\n",                 // a null key
      "\"a\": 1\n",                // a quoted block key
      "{\"a\\/\": 1, \"a\\/\": 2}\n",  // keys given twice, written with escapes
      "{'it''s': 1, 'it''s': 2}\n",
      "{\"a\\/b\": 1, \"a/b\": 2}\n",
      "[1,\n--- ]\n",             // a document marker inside a flow collection
      "{\"a\": 1,\n\"b\": [\n...\n]}\n",
      std::string(1025, 'k') + ": 1\n",  // keys beyond yaml-cpp's 1024 characters
      "{" + std::string(1025, 'k') + ": 1}\n",
      "{\"" + std::string(1023, 'k') + "\": 1}\n",
  };
  for (const std::string& t : declined) {
    EXPECT_FALSE(yaml::ParsePlain(t).has_value()) << t;
  }
}

// `base` edited at random, one or two characters at a time.
void ExpectRandomEditsAgree(const std::string& base, unsigned seed) {
  ASSERT_TRUE(yaml::ParsePlain(base).has_value());
  const std::string chars = " -:[]{},#'\"\n&*!|>?%@`.0a~\\";
  std::mt19937 rng(seed);
  int accepted = 0;
  constexpr int kEdits = 3000;
  for (int k = 0; k < kEdits; ++k) {
    std::string t = base;
    for (int e = 0; e < 1 + k % 2; ++e) {
      const size_t at = std::uniform_int_distribution<size_t>(0, t.size() - 1)(rng);
      const char c = chars[std::uniform_int_distribution<size_t>(0, chars.size() - 1)(rng)];
      switch (rng() % 3) {
        case 0: t[at] = c; break;
        case 1: t.insert(t.begin() + static_cast<std::ptrdiff_t>(at), c); break;
        default: t.erase(at, 1); break;
      }
    }
    const std::string d = Disagreement(t);
    ASSERT_EQ(d, "") << "edit " << k << ":\n" << t;
    accepted += yaml::ParsePlain(t).has_value();
  }
  // Many edits keep the text in the subset: the comparison is not vacuous.
  EXPECT_GT(accepted, kEdits / 6);
}

// A mistake is declined here, so ParseDocument words it as the yaml-cpp path
// does.
TEST(PlainYaml, MistakesGetTheYamlCppPathsMessages) {
  for (const std::string& t : {std::string("{'it''s': 1, 'it''s': 2}\n"), std::string("a: 1\nb: 2\na: 3\n")}) {
    const StatusOr<bool> read = yaml::Guarded<bool>("t.yaml", [&]() {
      (void)yaml::ParseDocument(t, "t.yaml");
      return true;
    });
    ASSERT_FALSE(read.ok()) << t;
    EXPECT_NE(read.message().find("duplicate key"), std::string::npos) << read.message();
  }
}

TEST(PlainYaml, RandomEditsOfADatasetAreDeclinedOrReadAsYamlCppReadsThem) {
  std::string base = FileText(ACTIVECAL_SOURCE_DIR "/datasets/box/dataset.yaml");
  base = base.substr(0, base.find('\n', 3000) + 1);
  ExpectRandomEditsAgree(base, 7);
  // The same as JSON, on several lines (as the detection cache is written).
  ExpectRandomEditsAgree(ToJson(YAML::Load(base), 2) + "\n", 8);
  // Quoted scalars with escapes, and no newline at the end.
  ExpectRandomEditsAgree("format: x\nname: \"a\\\\b \\\"q\\\"\"\nlist:\n- {k: 'it''s', v: [1, -2.5e-3]}\n- \"\\n\"\nlast: end", 9);
}

// The readers on a plain tree and on yaml-cpp's tree of the same text.
std::string ReadAll(const yaml::Node& root) {
  const StatusOr<std::string> read = yaml::Guarded<std::string>("t.yaml", [&]() {
    std::ostringstream out;
    const yaml::Node a = root.Required("a");
    out << a.Number() << " " << root.Required("n").Integer() << " " << root.Required("b").Bool() << " "
        << root.Required("s").String() << " " << root.Optional("missing").operator bool() << " "
        << root.Has("z") << " " << root.OptionalList("l").ListSize() << " " << root.Required("v").Vector3().sum()
        << " " << root.Required("p").Pose().translation.sum();
    return out.str();
  });
  return read.ok() ? read.value() : read.message();
}

TEST(PlainYaml, NodesReadAPlainTreeAsTheyReadYamlCpps) {
  const std::string good =
      "a: 1.5\nn: 3\nb: true\ns: \"x\"\nz: ~\nl: [1, 2]\nv: [1, 2, 3]\n"
      "p:\n  rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n  translation: [1, 2, 3]\n";
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"", ""},
      {"a: 1.5", "a: '1.5'"},       // a string, not a number
      {"a: 1.5", "a: 01.5"},        // a leading zero
      {"a: 1.5", "a: .nan"},
      {"a: 1.5", "a: [1]"},
      {"n: 3", "n: 3.5"},
      {"n: 3", "n: 99999999999"},
      {"b: true", "b: yes"},
      {"s: \"x\"", "s: [1]"},
      {"l: [1, 2]", "l: 5"},
      {"v: [1, 2, 3]", "v: [1, 2]"},
      {"v: [1, 2, 3]", "v: {x: 1}"},
      {"[1, 0, 0], [0, 1, 0]", "[1, 0, 0], [0, 2, 0]"},
      {"translation", "translate"},
      {"n: 3", "n:"},
  };
  for (const auto& [from, to] : edits) {
    std::string text = good;
    if (!from.empty()) text.replace(text.find(from), from.size(), to);
    ASSERT_TRUE(yaml::ParsePlain(text).has_value()) << text;
    const yaml::Node plain = yaml::ParseDocument(text, "t.yaml");
    const yaml::Node reference(yaml::ParseText(text, "t.yaml"), "");
    EXPECT_EQ(ReadAll(plain), ReadAll(reference)) << text;
  }
  // yaml-cpp's own exceptions: a key looked up in a scalar, a node used
  // after a missing key.
  const auto lookups = [](const yaml::Node& root) {
    const StatusOr<bool> a = yaml::Guarded<bool>("t.yaml", [&]() { return !!root.Optional("s").Optional("k"); });
    const StatusOr<bool> b =
        yaml::Guarded<bool>("t.yaml", [&]() { return root.Optional("missing").Optional("k").IsNull(); });
    const StatusOr<bool> c = yaml::Guarded<bool>("t.yaml", [&]() { return !!root.Required("s")[0]; });
    const StatusOr<bool> d = yaml::Guarded<bool>("t.yaml", [&]() { return !!root.Required("l")[7]; });
    return (a.ok() ? "ok" : a.message()) + "|" + (b.ok() ? "ok" : b.message()) + "|" + (c.ok() ? "ok" : c.message()) +
           "|" + (d.ok() ? std::to_string(*d) : d.message());
  };
  EXPECT_EQ(lookups(yaml::ParseDocument(good, "t.yaml")), lookups(yaml::Node(yaml::ParseText(good, "t.yaml"), "")));
  EXPECT_NE(lookups(yaml::ParseDocument(good, "t.yaml")).find("operator[] call on a scalar"), std::string::npos);
}

TEST(PlainYaml, BundledDatasetsReadTheSameThroughEitherTree) {
  const fs::path tmp = fs::path(::testing::TempDir()) / "plain_yaml_datasets";
  for (const char* name : {"box", "corridor", "round"}) {
    const fs::path dir = fs::path(ACTIVECAL_SOURCE_DIR "/datasets") / name;
    const std::string text = FileText(dir / "dataset.yaml");
    ASSERT_TRUE(yaml::ParsePlain(text).has_value()) << name;
    // The same text behind a directive, which only yaml-cpp reads.
    const fs::path other = tmp / name / "yaml_cpp";
    fs::create_directories(other);
    std::ofstream(other / "dataset.yaml") << "%YAML 1.2\n---\n" << text;
    ASSERT_FALSE(yaml::ParsePlain(FileText(other / "dataset.yaml")).has_value());
    auto plain = ReadDataset(dir.string());
    auto reference = ReadDataset(other.string());
    ASSERT_TRUE(plain.ok()) << plain.message();
    ASSERT_TRUE(reference.ok()) << reference.message();
    const fs::path a = tmp / name / "a", b = tmp / name / "b";
    ASSERT_TRUE(WriteDataset(*plain, a.string()).ok());
    ASSERT_TRUE(WriteDataset(*reference, b.string()).ok());
    EXPECT_EQ(FileText(a / "dataset.yaml"), FileText(b / "dataset.yaml")) << name;
  }
}

}  // namespace
}  // namespace activecal
