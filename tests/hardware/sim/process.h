#pragma once
// Test helper: start a program of the build (capsim, capsim-control) without a shell, stdout and
// stderr to files, and wait for it; several may run at once (serve + control).
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/spawned_process.h"

namespace capsim::hardware_test {

inline std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "capsim_hw_" + std::to_string(getpid()) + "_" + name;
}

using test_process::ReadAll;

// A build program with its stdout and stderr in per-test files named by `tag`.
struct Process : test_process::Process {
  void Start(const std::string& program, const std::vector<std::string>& args, const std::string& tag) {
    test_process::Process::Start(program, args, TempPath(tag + "_stdout.txt"), TempPath(tag + "_stderr.txt"));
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
