// One output transaction per run (datasets/FORMAT.md, "How the programs
// write"): every file a run writes (the result, the camera file, the
// detection cache, the report, CSVs, plots, rendered images) is first
// written into a hidden staging folder beside its destination
// (.activecal-XXXXXX in the nearest existing folder, so that the final
// rename stays on one file system), and only when all of them are written
// and flushed are they renamed into place, in the order they were staged.
// Each program stages its marker file last (the result, dataset.yaml,
// run.yaml), so a marker on disk means that every other output is there.
//
// Before the renames every staged file is checked: a regular file, flushed
// to disk (fsync: a full disk or a write error is an error here, with a
// non-zero exit, not a truncated file), a PNG complete to its IEND chunk
// (gnuplot does not always report a failed write). No output may land on an
// input of the same run (the dataset, its ground truth, its images, the
// scenario, the flag files, by file identity and by name), on an existing
// folder, or on another output of the run. The renames hold SIGINT and
// SIGTERM off and take an advisory lock on the destination folder, so that
// two runs writing the same outputs do not interleave theirs.
//
// Until Commit succeeds nothing is in place: a failed, refused or
// interrupted run removes its staging folders (the destructor), and the
// folders an output needs are created only by Commit. While anything is
// staged, SIGINT and SIGTERM only set the interrupt flag
// (apps/common/interrupt.h); callers check app::Interrupted() between
// steps, and Commit refuses to start once it is set.
#ifndef ACTIVECAL_APPS_COMMON_OUTPUT_TRANSACTION_H_
#define ACTIVECAL_APPS_COMMON_OUTPUT_TRANSACTION_H_

#include <sys/types.h>

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "geometry/status.h"

namespace activecal::app {

class OutputTransaction {
 public:
  // The flag files read (app::FlagFiles()) are inputs from the start.
  OutputTransaction();
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;

  // A file this run reads: no output may be it (compared by device and
  // inode, so a symlink or hard link to it counts) or have its name.
  void AddInput(const std::string& path);
  // A name no output may take even though no file has it now: a dataset
  // folder's dataset.yaml beside its dataset.json would replace the dataset.
  void ProtectName(const std::string& path);
  // A dataset folder's files: its dataset and ground truth (both names of
  // each), and every image it names.
  void AddDatasetInputs(const std::string& dir, const std::vector<std::string>& images);

  // Checks an output before the run does its work: not an input, not an
  // existing folder, not another output's path, a name within NAME_MAX and a
  // folder that can be made. `role` names it in messages ("the result").
  Status Declare(const std::string& path, const std::string& role);
  // The same for an output folder (its files are checked at Commit).
  Status DeclareFolder(const std::string& path, const std::string& role);

  // Where to write `path`: its place in the staging area (the folder holding
  // it exists). Errors: the staging folder cannot be made, or the path is
  // already staged.
  StatusOr<std::string> StageFile(const std::string& path);
  // StageFile, then `contents` written there and flushed; a write error
  // names `path` and the reason (No space left on device, File too large).
  Status WriteFile(const std::string& path, const std::string& contents);
  // A folder whose every file becomes an output: returns its staged copy to
  // write into (the report, rendered images, an experiment's files). Files
  // of the folder that are also staged on their own keep their own place in
  // the order; the rest are renamed at the folder's place, in name order.
  // Files of an existing folder that the run does not write are left alone.
  StatusOr<std::string> StageFolder(const std::string& path);

  // Checks and renames everything staged (see above). After a failed rename
  // the message says which outputs were already in place.
  Status Commit();
  // The outputs renamed into place, in order.
  const std::vector<std::string>& committed() const { return committed_; }

  // `message` with staging paths replaced by their destinations, for errors
  // of writers that wrote into a staged folder.
  std::string Describe(const std::string& message) const;

 private:
  struct Root {
    std::string existing;  // the nearest existing folder of the outputs it serves
    std::string staging;   // existing/.activecal-XXXXXX
  };
  struct Entry {
    std::string final_path, staged;
    bool folder = false;
  };

  Status CheckTarget(const std::string& final_path, const std::string& role) const;
  StatusOr<std::string> Staged(const std::string& final_path, bool folder);
  bool IsInput(const std::string& final_path) const;

  std::set<std::pair<dev_t, ino_t>> input_ids_;
  std::set<std::string> input_names_;
  std::map<std::string, std::string> declared_;  // final path -> role
  std::vector<Root> roots_;
  std::vector<Entry> entries_;
  std::vector<std::string> committed_;
  bool in_output_phase_ = false;
  bool done_ = false;
};

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_OUTPUT_TRANSACTION_H_
