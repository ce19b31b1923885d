#pragma once
// The output folder of a command (--out): created with its parents when absent and checked to be
// a writable folder before anything is run, so that an output that cannot be written is bad input
// (exit code 2) found up front, not a failure halfway. A folder this object created is removed
// again unless Keep() is called: a run rejected after the folder was made leaves nothing behind.
#include <string>

namespace capsim::app {

class OutputDir {
 public:
  // Throws InputError "OPTION DIR: <why>" when DIR is not a folder, cannot be created or is not
  // writable.
  OutputDir(const std::string& path, const std::string& option = "--out");
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // A run is about to write here: a folder that already holds a run's results (log.csv,
  // summary.json, run_source.json, trial_<k>/) is refused with InputError, or with `force` those
  // files and folders alone are removed first (never anything else in the folder).
  void ClaimForRun(bool force);
  // The run has written its outputs (or its log of a failed run): leave the folder.
  void Keep() { keep_ = true; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string created_root_;  // the outermost folder this object created
  bool created_ = false;
  bool keep_ = false;
};

}  // namespace capsim::app
