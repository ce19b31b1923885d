#pragma once
// Test helper: start a program of the build (capsim, capsim-control) without a shell, with stdout
// and stderr to files, and wait for it; several may run at once (serve + control). Used by the CLI
// tests (tests/app/cli_runner.h) and the hardware tests (tests/hardware/sim/process.h).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern char** environ;

namespace capsim::test_process {

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct Process {
  pid_t pid = -1;
  bool spawn_failed = false;
  std::string out_path, err_path;
  int exit_code = -1;
  std::string out, err;

  Process() = default;
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // program: a file in the build directory (CAPSIM_BINARY_DIR)
  void Start(const std::string& program, const std::vector<std::string>& args,
             const std::string& stdout_path, const std::string& stderr_path) {
    const std::string exe = std::string(CAPSIM_BINARY_DIR) + "/" + program;
    out_path = stdout_path;
    err_path = stderr_path;
    std::vector<std::string> argv_s = {exe};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ) != 0) {
      pid = -1;
      spawn_failed = true;
    }
    posix_spawn_file_actions_destroy(&actions);
  }
  void Wait() {
    if (pid <= 0) return;
    int status = 0;
    waitpid(pid, &status, 0);
    exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    out = ReadAll(out_path);
    err = ReadAll(err_path);
    pid = -1;
  }
  ~Process() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      Wait();
    }
  }
};

}  // namespace capsim::test_process
