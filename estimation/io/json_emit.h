// A YAML::Node document tree written as JSON or as YAML, for the programs'
// outputs (the result file, the detection cache, the plan): yaml-cpp reads
// JSON but writes only YAML, and its YAML emitter writes every string plain,
// so that a string that looks like a number (a dataset folder named `1e5`,
// an image named `00012`, an all-digit image hash) or like true or null
// would come back as a number, a boolean or nothing.
//
// A node tree does not say which scalars are strings: builders mark them
// with StringNode (the tag "!", which is also what yaml-cpp gives a quoted
// scalar it parses, so a tree read from a file keeps its strings). Then a
// scalar is written bare only when it is not so marked and is spelt as a
// JSON number, true, false or null; everything else is a quoted string.
// Non-finite numbers, which JSON cannot spell, are written as the strings
// ".nan", ".inf" and "-.inf".
#ifndef ACTIVECAL_ESTIMATION_JSON_EMIT_H_
#define ACTIVECAL_ESTIMATION_JSON_EMIT_H_

#include <string>

#include <yaml-cpp/yaml.h>

namespace activecal {

// A string scalar that is always written quoted.
YAML::Node StringNode(const std::string& value);

// Whether the scalar node is written bare: a number (JSON's grammar), true,
// false or null, not marked as a string.
bool IsBareScalar(const YAML::Node& scalar);

// Pretty-printed JSON (two-space indent), sequences of scalars on one line;
// no trailing newline.
std::string ToJson(const YAML::Node& node);
// The same as it is written `indent` spaces deep inside a document (its
// inner lines indented so much more), to be pasted there.
std::string ToJson(const YAML::Node& node, int indent);

// YAML with the same quoting rule (strings double-quoted), the nodes' flow
// or block styles kept; no trailing newline.
std::string ToYaml(const YAML::Node& node);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_JSON_EMIT_H_
