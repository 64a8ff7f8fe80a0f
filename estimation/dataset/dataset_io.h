// Reading and writing the dataset contract (datasets/FORMAT.md) with yaml-cpp,
// which reads JSON too. Every failure names the file, the key path (e.g.
// `observations[12].joints`) and the reason, in one line.
#ifndef ACTIVECAL_ESTIMATION_DATASET_IO_H_
#define ACTIVECAL_ESTIMATION_DATASET_IO_H_

#include <optional>
#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "geometry/status.h"

namespace activecal {

struct DatasetReadOptions {
  // Check that every observation's image file exists (not that it decodes).
  bool check_images = true;
};

// Reads DIR/dataset.yaml, else DIR/dataset.json, and validates it fully:
// required keys, lengths, numbers (no NaN or Inf), positive pitch and focal
// length, rotations (orthonormal to 1e-6, or to 1e-3 and re-orthonormalised
// with a warning), ids in range, station indices in range, joint counts
// equal to the DH table or URDF chain, images present.
// Error messages read "FILE: KEY: reason". `warnings` (may be null: then
// they are logged) receives one line per kind of repair made.
StatusOr<Dataset> ReadDataset(const std::string& dir, const DatasetReadOptions& options = {},
                              std::vector<std::string>* warnings = nullptr);

// Key paths in DIR's dataset file that the contract does not define (e.g.
// "camera.pixel_pich"). The reader ignores them, so that the format can be
// extended; the checker lists them, since a misspelt optional key is silent
// otherwise. Empty when there are none or the file cannot be parsed.
std::vector<std::string> UnknownDatasetKeys(const std::string& dir);

// Path of DIR/ground_truth.yaml or .json, or nullopt when there is none.
std::optional<std::string> FindGroundTruth(const std::string& dir);
// Reads and validates ground truth against its dataset (station count, base type).
StatusOr<GroundTruth> ReadGroundTruth(const std::string& dir, const Dataset& dataset);

// The dataset as a program reading its file sees it: emitted as
// dataset.yaml's text and parsed back by the reader (images not checked),
// so that a dataset built in memory (the public API's, from arrays) and the
// same dataset written and read back are one and the same to the bit (a
// rotation is read from its matrix, not kept as the quaternion it was
// built from), and so that it meets the contract in full. `dir` resolves
// relative paths; errors are the reader's, naming `name` as the file.
// `text` (may be null) receives the dataset.yaml text it was read from:
// written as it is, a program reads back this very dataset (a second
// round trip could move a rotation by an ulp).
StatusOr<Dataset> CanonicalDataset(const Dataset& dataset, const std::string& dir, const std::string& name,
                                   std::string* text = nullptr);

// Write DIR/dataset.yaml (DIR/ground_truth.yaml) atomically, numbers in
// round-trip precision, deterministic bytes. DIR is created if needed.
Status WriteDataset(const Dataset& dataset, const std::string& dir);
Status WriteGroundTruth(const GroundTruth& truth, const std::string& dir);

// How a dataset in `dataset_dir` names the image `file`: relative to the
// folder (generic separators), or absolute when asked or when no relative
// path leads there.
std::string DatasetImagePath(const std::string& file, const std::string& dataset_dir, bool absolute);

// Writes `contents` to `path` through a temporary file in the same folder and
// a rename, so a reader sees the old file or the new one, never half of one.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// FNV-1a 64-bit hash of a file's bytes as 16 hex digits, or "missing" when it
// cannot be read or is not a regular file: cheap, and enough to tell a
// changed input (run.yaml, detections.json), not a cryptographic hash.
std::string HashFile(const std::string& path);
// The same hash of bytes in memory.
std::string HashBytes(const std::string& bytes);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DATASET_IO_H_
