#pragma once
// Test helper: start a program of the build (capsim, capsim-control) without a shell, stdout and
// stderr to files, and wait for it; several may run at once (serve + control).
#include <fcntl.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

namespace capsim::hardware_test {

inline std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "capsim_hw_" + std::to_string(getpid()) + "_" + name;
}

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct Process {
  pid_t pid = -1;
  std::string out_path, err_path;
  int exit_code = -1;
  std::string out, err;

  // program: a file in the build directory
  void Start(const std::string& program, const std::vector<std::string>& args, const std::string& tag) {
    const std::string exe = std::string(CAPSIM_BINARY_DIR) + "/" + program;
    out_path = TempPath(tag + "_stdout.txt");
    err_path = TempPath(tag + "_stderr.txt");
    std::vector<std::string> argv_s = {exe};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ) != 0) pid = -1;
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

// A UDP port that was free a moment ago (bound to port 0, then released).
inline int FreeUdpPort() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

}  // namespace capsim::hardware_test
