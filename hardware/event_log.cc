// Event log (see event_log.h).
#include "hardware/event_log.h"

#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace capsim::hardware {

const char* EventKindName(EventKind kind) {
  switch (kind) {
    case EventKind::kConnected: return "connected";
    case EventKind::kPacketDropped: return "packet-dropped";
    case EventKind::kPacketLost: return "packet-lost";
    case EventKind::kDuplicate: return "duplicate";
    case EventKind::kReordered: return "reordered";
    case EventKind::kWatchdog: return "watchdog";
    case EventKind::kResumed: return "resumed";
    case EventKind::kPeerSilent: return "peer-silent";
    case EventKind::kSpeedLimit: return "speed-limit";
    case EventKind::kForceLimit: return "force-limit";
    case EventKind::kSensorStale: return "sensor-stale";
    case EventKind::kSensorLost: return "sensor-lost";
    case EventKind::kStop: return "stop";
    case EventKind::kCount: break;
  }
  return "unknown";
}

std::uint64_t MonotonicNanoseconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

double MonotonicSeconds() { return static_cast<double>(MonotonicNanoseconds()) * 1e-9; }

EventLog::~EventLog() {
  if (file_) std::fclose(file_);
}

bool EventLog::Open(const std::string& path, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    *error = path + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  if (file_) std::fclose(file_);
  file_ = f;
  t0_ = MonotonicSeconds();
  std::fprintf(file_, "wall_s,time_s,event,detail\n");
  std::fflush(file_);
  return true;
}

void EventLog::Log(EventKind kind, double time, const std::string& detail) {
  const std::uint64_t n = ++counts_[static_cast<int>(kind)];
  if (!file_ || n > static_cast<std::uint64_t>(max_lines_per_kind) + 1) return;
  std::string text = n > static_cast<std::uint64_t>(max_lines_per_kind)
                         ? "further events of this kind counted only"
                         : detail;
  for (char& c : text) {
    if (c == ',' || c == '\n' || c == '"') c = ';';  // one CSV field, no quoting needed
  }
  std::fprintf(file_, "%.6f,%.17g,%s,%s\n", MonotonicSeconds() - t0_, time, EventKindName(kind),
               text.c_str());
  std::fflush(file_);
}

std::uint64_t EventLog::total() const {
  std::uint64_t sum = 0;
  for (std::uint64_t c : counts_) sum += c;
  return sum;
}

std::string EventLog::Summary() const {
  std::string s;
  for (int k = 0; k < static_cast<int>(EventKind::kCount); ++k) {
    if (counts_[k] == 0) continue;
    if (!s.empty()) s += ' ';
    s += std::string(EventKindName(static_cast<EventKind>(k))) + "=" + std::to_string(counts_[k]);
  }
  return s.empty() ? "none" : s;
}

}  // namespace capsim::hardware
