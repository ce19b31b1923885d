#include "app/output_dir.h"

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "common/input_error.h"

namespace capsim::app {

namespace fs = std::filesystem;

OutputDir::OutputDir(const std::string& path, const std::string& option) : path_(path) {
  const std::string name = option + " " + path + ": ";
  if (path.empty()) throw InputError(option + ": expected a folder, got nothing");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw InputError(name + "expected a folder, got an existing file");
  } else {
    // the first ancestor that does not exist yet is what a rejected run must remove again
    fs::path first = fs::absolute(path, ec);
    while (first.has_parent_path() && first.parent_path() != first &&
           !fs::exists(first.parent_path(), ec)) {
      first = first.parent_path();
    }
    created_root_ = first.string();
    created_ = true;
    if (!fs::create_directories(path, ec) || ec) {
      const std::string why = ec.message();
      fs::remove_all(created_root_, ec);
      throw InputError(name + "cannot create the folder (" + why + ")");
    }
  }
  if (access(path.c_str(), W_OK | X_OK) != 0) {
    if (created_) fs::remove_all(created_root_, ec);
    throw InputError(name + "the folder is not writable");
  }
}

namespace {

bool IsRunFile(const fs::path& name) {
  static const char* const kRunFiles[] = {"log.csv",          "summary.json",     "run_source.json",
                                          "log.csv.tmp",      "summary.json.tmp", "run_source.json.tmp"};
  for (const char* f : kRunFiles) {
    if (name == f) return true;
  }
  return false;
}

// trial_<digits>
bool IsTrialFolder(const fs::path& name) {
  const std::string s = name.string();
  if (s.rfind("trial_", 0) != 0 || s.size() == 6) return false;
  return s.find_first_not_of("0123456789", 6) == std::string::npos;
}

}  // namespace

void OutputDir::ClaimForRun(bool force) {
  if (created_) return;
  std::vector<fs::path> run_entries;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(path_, ec)) {
    const fs::path name = e.path().filename();
    if ((IsRunFile(name) && e.is_regular_file()) || (IsTrialFolder(name) && e.is_directory())) {
      run_entries.push_back(e.path());
    }
  }
  if (run_entries.empty()) return;
  if (!force) {
    throw InputError("--out " + path_ + ": holds the results of another run (" +
                     run_entries.front().filename().string() +
                     "); give --force to replace them, or another folder");
  }
  for (const fs::path& p : run_entries) {
    fs::remove_all(p, ec);
    if (ec) throw InputError("--out " + path_ + ": cannot remove " + p.string() + " (" + ec.message() + ")");
  }
}

OutputDir::~OutputDir() {
  if (created_ && !keep_) {
    std::error_code ec;
    fs::remove_all(created_root_, ec);
  }
}

}  // namespace capsim::app
