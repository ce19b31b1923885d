#pragma once
// A child process started with fork/execvp from an argument vector (never a shell, so no quoting or
// injection issues with paths), with its stdin optionally fed from a pipe and its stdout and stderr
// captured. Used to pipe frames into ffmpeg and, in tests, to run ffprobe.
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace capsim::render {

// The full path of `program` if it is executable: as given when it contains '/', else the first
// match in $PATH. Empty if none.
std::string FindExecutable(const std::string& program);

class Subprocess {
 public:
  // Starts argv[0] (looked up with FindExecutable) with argv. stdin is a pipe if `pipe_stdin`, else
  // /dev/null. Throws RenderError "<argv[0]>: ..." if the program is not found or cannot start.
  Subprocess(const std::vector<std::string>& argv, bool pipe_stdin);
  // A child still running is killed (SIGKILL) and reaped.
  ~Subprocess();
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;

  // Writes all `size` bytes to the child's stdin, collecting its output meanwhile so neither side
  // blocks. False if the child stopped reading (it exited or closed stdin); never raises SIGPIPE.
  bool Write(const std::uint8_t* data, std::size_t size);
  // Closes stdin, reads stdout/stderr to the end and reaps the child: its exit code, or 128 +
  // signal.
  int Wait();

  const std::string& out() const { return out_; }
  const std::string& err() const { return err_; }

 private:
  void Drain(bool block);
  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  int stdout_fd_ = -1;
  int stderr_fd_ = -1;
  std::string out_;
  std::string err_;
};

// Runs argv to completion with no input; returns the exit code and fills the captured output.
int RunProcess(const std::vector<std::string>& argv, std::string* out, std::string* err);

}  // namespace capsim::render
