#pragma once
// Shared by the end-to-end CLI tests: run build/capsim without a shell and capture its output.
// Temporary files carry the test process id, so tests that ctest runs in parallel never collide.
#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/spawned_process.h"

namespace capsim::cli_test {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "capsim_app_" + std::to_string(getpid()) + "_" + name;
}

using test_process::ReadAll;

inline std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

inline std::string SourcePath(const std::string& relative) {
  return std::string(CAPSIM_SOURCE_DIR) + "/" + relative;
}

// Runs build/capsim with `args` (no shell), capturing stdout and stderr.
inline RunResult RunCapsim(const std::vector<std::string>& args) {
  test_process::Process p;
  p.Start("capsim", args, TempPath("stdout.txt"), TempPath("stderr.txt"));
  p.Wait();
  RunResult r;
  r.exit_code = p.exit_code;
  r.out = p.out;
  r.err = p.spawn_failed ? std::string("posix_spawn failed") : p.err;
  return r;
}

}  // namespace capsim::cli_test
