// The one YAML writing layer: numbers, flow vectors and poses as the dataset
// contract writes them (datasets/FORMAT.md), for the dataset and ground-truth
// writer (estimation/dataset/dataset_io.h) and the programs' own YAML outputs.
#ifndef ACTIVECAL_ESTIMATION_IO_YAML_WRITER_H_
#define ACTIVECAL_ESTIMATION_IO_YAML_WRITER_H_

#include <initializer_list>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "geometry/rigid3.h"

namespace activecal::yaml {

// How a number is spelt.
enum class NumberForm {
  // The shortest decimal that reads back to exactly the same double
  // (std::to_chars), so that read(write(d)) == d: files that are read back.
  kRoundTrip,
  // The emitter's own spelling (its SetDoublePrecision): reports, and JSON
  // emitted with quoted strings, where a number written as text would be
  // quoted.
  kEmitter,
};

// The kRoundTrip spelling. Non-finite values get YAML's (.nan, .inf, -.inf),
// so that a reader checking the bytes names them.
std::string FormatNumber(double v);

void EmitNumber(YAML::Emitter& out, double v, NumberForm form = NumberForm::kRoundTrip);
// A flow list [a, b, ...].
void EmitVector(YAML::Emitter& out, const Eigen::Ref<const Eigen::VectorXd>& v,
                NumberForm form = NumberForm::kRoundTrip);
void EmitNumbers(YAML::Emitter& out, std::initializer_list<double> values,
                 NumberForm form = NumberForm::kRoundTrip);
// The contract's pose: {rotation: [[r11, r12, r13], [..], [..]], translation: [x, y, z]},
// the map in block style, its rows and translation in flow style.
void EmitPose(YAML::Emitter& out, const Rigid3d& pose);

// `key: value` entries of a map, the value as above.
void EmitNumber(YAML::Emitter& out, const char* key, double v, NumberForm form = NumberForm::kRoundTrip);
void EmitVector(YAML::Emitter& out, const char* key, const Eigen::Ref<const Eigen::VectorXd>& v,
                NumberForm form = NumberForm::kRoundTrip);
void EmitNumbers(YAML::Emitter& out, const char* key, std::initializer_list<double> values,
                 NumberForm form = NumberForm::kRoundTrip);
void EmitPose(YAML::Emitter& out, const char* key, const Rigid3d& pose);

// Begins a list: block style, or flow `[]` when it will be empty (YAML's
// block style has no spelling for an empty list).
void BeginList(YAML::Emitter& out, bool empty);
void BeginList(YAML::Emitter& out, const char* key, bool empty);

// Node builders, for documents assembled as a YAML::Node tree (the result
// file, the detection cache; written as YAML or through ToJson): the node in
// flow style, a flow list of numbers, a matrix as a flow list of rows, the
// contract's pose.
YAML::Node FlowNode(YAML::Node node);
YAML::Node VectorNode(const std::vector<double>& values);
YAML::Node MatrixNode(const Eigen::MatrixXd& m);
YAML::Node PoseNode(const Rigid3d& pose);

}  // namespace activecal::yaml

#endif  // ACTIVECAL_ESTIMATION_IO_YAML_WRITER_H_
