#include "app/output_dir.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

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

OutputDir::~OutputDir() {
  if (created_ && !keep_) {
    std::error_code ec;
    fs::remove_all(created_root_, ec);
  }
}

}  // namespace capsim::app
