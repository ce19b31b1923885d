#include "render/subprocess.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "render/render_error.h"

namespace capsim::render {
namespace {

bool IsExecutableFile(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(path.c_str(), X_OK) == 0;
}

void CloseFd(int* fd) {
  if (*fd >= 0) close(*fd);
  *fd = -1;
}

// Reads what is available on *fd into *sink; closes it at end of file.
void ReadSome(int* fd, std::string* sink) {
  char buf[4096];
  const ssize_t n = read(*fd, buf, sizeof buf);
  if (n > 0) {
    sink->append(buf, static_cast<std::size_t>(n));
  } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
    CloseFd(fd);
  }
}

}  // namespace

std::string FindExecutable(const std::string& program) {
  if (program.empty()) return "";
  if (program.find('/') != std::string::npos) return IsExecutableFile(program) ? program : "";
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env != nullptr ? path_env : "/usr/local/bin:/usr/bin:/bin";
  std::size_t begin = 0;
  while (begin <= path.size()) {
    std::size_t end = path.find(':', begin);
    if (end == std::string::npos) end = path.size();
    const std::string dir = end > begin ? path.substr(begin, end - begin) : ".";
    const std::string candidate = dir + "/" + program;
    if (IsExecutableFile(candidate)) return candidate;
    begin = end + 1;
  }
  return "";
}

Subprocess::Subprocess(const std::vector<std::string>& argv, bool pipe_stdin) {
  if (argv.empty()) throw RenderError("subprocess: expected a program name");
  const std::string exe = FindExecutable(argv[0]);
  if (exe.empty()) throw RenderError(argv[0] + ": program not found (looked in $PATH)");
  int in_pipe[2] = {-1, -1};
  int out_pipe[2] = {-1, -1};
  int err_pipe[2] = {-1, -1};
  // the exec-status pipe closes on a successful exec; a failed one sends errno through it
  int status_pipe[2] = {-1, -1};
  if ((pipe_stdin && pipe2(in_pipe, O_CLOEXEC) != 0) || pipe2(out_pipe, O_CLOEXEC) != 0 ||
      pipe2(err_pipe, O_CLOEXEC) != 0 || pipe2(status_pipe, O_CLOEXEC) != 0) {
    const std::string why = std::strerror(errno);
    for (int* p : {in_pipe, out_pipe, err_pipe, status_pipe}) {
      CloseFd(&p[0]);
      CloseFd(&p[1]);
    }
    throw RenderError(argv[0] + ": cannot create pipes: " + why);
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  pid_ = fork();
  if (pid_ == 0) {
    // child: only async-signal-safe calls until exec
    int in = pipe_stdin ? in_pipe[0] : open("/dev/null", O_RDONLY);
    if (in < 0 || dup2(in, 0) < 0 || dup2(out_pipe[1], 1) < 0 || dup2(err_pipe[1], 2) < 0) {
      const int e = errno;
      (void)!write(status_pipe[1], &e, sizeof e);
      _exit(127);
    }
    execv(exe.c_str(), args.data());
    const int e = errno;
    (void)!write(status_pipe[1], &e, sizeof e);
    _exit(127);
  }
  const int fork_errno = errno;
  CloseFd(&in_pipe[0]);
  CloseFd(&out_pipe[1]);
  CloseFd(&err_pipe[1]);
  CloseFd(&status_pipe[1]);
  stdin_fd_ = in_pipe[1];
  stdout_fd_ = out_pipe[0];
  stderr_fd_ = err_pipe[0];
  if (pid_ < 0) {
    CloseFd(&stdin_fd_);
    CloseFd(&stdout_fd_);
    CloseFd(&stderr_fd_);
    CloseFd(&status_pipe[0]);
    throw RenderError(argv[0] + ": cannot fork: " + std::strerror(fork_errno));
  }
  int child_errno = 0;
  ssize_t n;
  do {
    n = read(status_pipe[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  CloseFd(&status_pipe[0]);
  if (n > 0) {
    Wait();
    throw RenderError(argv[0] + ": cannot start " + exe + ": " + std::strerror(child_errno));
  }
  for (int fd : {stdin_fd_, stdout_fd_, stderr_fd_}) {
    if (fd >= 0) fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  }
}

Subprocess::~Subprocess() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    CloseFd(&stdin_fd_);
    CloseFd(&stdout_fd_);
    CloseFd(&stderr_fd_);
    int status;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }
}

void Subprocess::Drain(bool block) {
  pollfd fds[2];
  int n = 0;
  if (stdout_fd_ >= 0) fds[n++] = {stdout_fd_, POLLIN, 0};
  if (stderr_fd_ >= 0) fds[n++] = {stderr_fd_, POLLIN, 0};
  if (n == 0) return;
  if (poll(fds, n, block ? -1 : 0) <= 0) return;
  for (int i = 0; i < n; ++i) {
    if (fds[i].revents == 0) continue;
    if (fds[i].fd == stdout_fd_)
      ReadSome(&stdout_fd_, &out_);
    else
      ReadSome(&stderr_fd_, &err_);
  }
}

bool Subprocess::Write(const std::uint8_t* data, std::size_t size) {
  if (stdin_fd_ < 0) return false;
  // a child that exits while we write would deliver SIGPIPE and kill this process: block it for
  // this thread and swallow any that became pending, so the failure is a return value instead
  sigset_t pipe_set;
  sigset_t old_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  bool ok = true;
  while (size > 0) {
    pollfd fds[3];
    int n = 0;
    fds[n++] = {stdin_fd_, POLLOUT, 0};
    if (stdout_fd_ >= 0) fds[n++] = {stdout_fd_, POLLIN, 0};
    if (stderr_fd_ >= 0) fds[n++] = {stderr_fd_, POLLIN, 0};
    if (poll(fds, n, -1) < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    for (int i = 1; i < n; ++i) {
      if (fds[i].revents == 0) continue;
      if (fds[i].fd == stdout_fd_)
        ReadSome(&stdout_fd_, &out_);
      else
        ReadSome(&stderr_fd_, &err_);
    }
    if (fds[0].revents & (POLLERR | POLLHUP)) {
      ok = false;
      break;
    }
    if (fds[0].revents & POLLOUT) {
      const ssize_t w = write(stdin_fd_, data, size);
      if (w < 0) {
        if (errno == EINTR || errno == EAGAIN) continue;
        ok = false;
        break;
      }
      data += w;
      size -= static_cast<std::size_t>(w);
    }
  }
  if (!ok) {
    const timespec zero = {0, 0};
    sigset_t pending;
    sigpending(&pending);
    if (sigismember(&pending, SIGPIPE)) sigtimedwait(&pipe_set, nullptr, &zero);
    CloseFd(&stdin_fd_);
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  return ok;
}

int Subprocess::Wait() {
  if (pid_ <= 0) return -1;
  CloseFd(&stdin_fd_);
  while (stdout_fd_ >= 0 || stderr_fd_ >= 0) Drain(true);
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

int RunProcess(const std::vector<std::string>& argv, std::string* out, std::string* err) {
  Subprocess process(argv, false);
  const int code = process.Wait();
  if (out != nullptr) *out = process.out();
  if (err != nullptr) *err = process.err();
  return code;
}

}  // namespace capsim::render
