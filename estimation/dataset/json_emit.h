// A YAML::Node tree written as JSON, for the programs' .json outputs (the
// result file, detections.json): yaml-cpp reads JSON but writes only YAML.
// Scalars that parse as numbers, true and false are written bare, everything
// else as a quoted string; null nodes as null.
#ifndef ACTIVECAL_ESTIMATION_JSON_EMIT_H_
#define ACTIVECAL_ESTIMATION_JSON_EMIT_H_

#include <string>

namespace YAML {
class Node;
}

namespace activecal {

// Pretty-printed (two-space indent), sequences of scalars on one line; no
// trailing newline.
std::string ToJson(const YAML::Node& node);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_JSON_EMIT_H_
