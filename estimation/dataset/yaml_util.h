// Small path-aware readers over yaml-cpp nodes, so that a bad file gets one
// message naming the file, the key path and the reason. Used by the scenario
// reader; they throw YamlError, which the public readers catch and turn into a
// Status, so no exception leaves the library.
#ifndef ACTIVECAL_ESTIMATION_YAML_UTIL_H_
#define ACTIVECAL_ESTIMATION_YAML_UTIL_H_

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "geometry/rigid3.h"

namespace activecal::yaml {

// "KEY: reason" (the file is prepended by whoever catches it).
class YamlError : public std::runtime_error {
 public:
  YamlError(const std::string& key, const std::string& reason)
      : std::runtime_error(key + ": " + reason) {}
};

// A node with the key path that led to it, e.g. "observations[3].joints".
struct Node {
  YAML::Node node;
  std::string path;

  bool Has(const std::string& key) const;
  Node Child(const std::string& key) const;     // throws when missing
  Node Optional(const std::string& key) const;  // a null node when missing
  Node At(size_t i) const;
  size_t Size() const;  // sequence length; throws when not a sequence
  bool IsNull() const { return !node || node.IsNull(); }

  double Double() const;  // finite number, throws otherwise
  double PositiveDouble() const;
  double NonNegativeDouble() const;
  int Int() const;
  bool Bool() const;
  std::string String() const;
  std::vector<double> Doubles() const;        // any length
  std::vector<double> Doubles(size_t n) const;  // exactly n
  Eigen::Vector2d Vector2() const;
  Eigen::Vector3d Vector3() const;
  // {rotation: [[..],[..],[..]], translation: [x, y, z]}, rotation
  // orthonormal to 1e-6 with det +1.
  Rigid3d Pose() const;
};

// Loads a YAML or JSON file; throws YamlError("(file)", reason) when it is
// missing, empty or malformed.
Node LoadFile(const std::string& path);

// Emits a pose in the contract's form.
void EmitPose(YAML::Emitter& out, const Rigid3d& pose);
void EmitVector(YAML::Emitter& out, const double* values, int n);

}  // namespace activecal::yaml

#endif  // ACTIVECAL_ESTIMATION_YAML_UTIL_H_
