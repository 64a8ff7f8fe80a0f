// A fast reader for the plain subset of YAML and JSON that tools write (our
// writers, json.dump, yaml.safe_dump without aliases), read into a compact
// tree that yaml::Node (estimation/io/yaml_reader.h) reads exactly as it
// reads yaml-cpp's: on a 28-view, 408-corner dataset (730 KB) yaml-cpp's event
// pass and tree take 0.3 s, this 0.02 s.
//
// It accepts only what it fully understands and declines (nullopt) anything
// else, for yaml-cpp to read and to word the error: the caller then takes
// the yaml-cpp path, with its checks (yaml_reader.h). Accepted:
//  - printable ASCII text and newlines (no tab, carriage return, byte >= 0x80
//    or other control);
//  - block mappings whose keys are names ([A-Za-z0-9_][A-Za-z0-9_.-]*)
//    followed by ": " or ":" at the line's end, each key once; block lists
//    ("- " items, also at their key's indent); a block mapping may start on
//    an item's line ("- id: 0");
//  - values on the key's or item's line: a plain scalar (to the line's end
//    or " #"; not starting with an indicator, holding no ": "), a quoted
//    one ('...' with '', or "..." with the escapes \" \\ \/ \b \f \n \r \t),
//    or a flow collection ([...], {...}) on that line; a whole document that
//    is one flow collection (JSON) may span lines;
//  - flow scalars made of [A-Za-z0-9_.+~/-] or quoted; flow mappings of
//    key: value pairs, each key once;
//  - comments: from '#' at a line's start or after a space.
// Declined, among others: anchors, aliases, tags, directives, document
// markers, block scalars (| and >), multi-line plain or quoted scalars,
// complex keys, a key given twice, empty flow entries, trailing commas, a
// document that is a scalar or only comments, more than
// limits::kMaxYamlNodes nodes, nesting deeper than kMaxPlainDepth.
//
// Scalars keep yaml-cpp's meaning: a plain "~", "null", "Null", "NULL" or an
// empty value is null; a quoted scalar is a string (yaml-cpp's tag "!").
#ifndef ACTIVECAL_ESTIMATION_IO_PLAIN_YAML_H_
#define ACTIVECAL_ESTIMATION_IO_PLAIN_YAML_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace activecal::yaml {

// Deeper nesting is left to yaml-cpp (its own limit words the error).
inline constexpr int kMaxPlainDepth = 200;

// 12 bytes a node: a 730 kB dataset's tree is 2 MB (its first touch of
// memory costs more than the parse).
struct PlainNode {
  enum class Kind : uint8_t { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  bool quoted = false;   // a quoted scalar: a string, never a number
  bool flow = false;     // a collection written [...] or {...}
  bool decoded = false;  // a scalar whose escapes were resolved (its text follows the document's)
  // kScalar: its text, PlainTree::text[begin, begin + size) (escapes
  // resolved); kSequence: its items, PlainTree::children[begin, begin +
  // size); kMap: key, value, key, value, ... there, in file order.
  uint32_t begin = 0, size = 0;
};

// Node 0 is the document's root.
struct PlainTree {
  std::string text;  // the document, then the quoted scalars with escapes resolved
  std::vector<PlainNode> nodes;
  std::vector<uint32_t> children;

  const PlainNode& at(uint32_t i) const { return nodes[i]; }
  std::string_view Scalar(uint32_t i) const { return std::string_view(text).substr(at(i).begin, at(i).size); }
  // The k-th child (items; a mapping's keys and values alternate).
  uint32_t Child(uint32_t i, size_t k) const { return children[at(i).begin + k]; }
  // A mapping's value for `key`, or nullopt.
  std::optional<uint32_t> Find(uint32_t map, const char* key) const;
};

// The tree of `text` (kept in the tree), or nullopt where the text is
// outside the subset.
std::optional<PlainTree> ParsePlain(std::string text);

// The node as yaml-cpp would have built it (plain scalars tagged "?",
// quoted ones "!"): for the few readers that work on yaml-cpp nodes.
YAML::Node ToYamlCpp(const PlainTree& tree, uint32_t node);

}  // namespace activecal::yaml

#endif  // ACTIVECAL_ESTIMATION_IO_PLAIN_YAML_H_
