#pragma once
// The safety and link events of a hardware session (capsim-control, capsim serve), as CSV lines
//   wall_s,time_s,event,detail
// (wall_s: seconds since the log was opened, monotonic clock; time_s: the control/sample time the
// event refers to, NaN if none). Lines are written and flushed as they happen, so a killed
// process keeps its events; every event is also counted by kind. Repeated events of one kind
// are written at most max_lines_per_kind times (then once "... further events counted only"),
// so a flood of bad packets cannot fill a disk; the counts stay exact.
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

namespace capsim::hardware {

enum class EventKind : int {
  kConnected = 0,   // a peer said hello / first packet
  kPacketDropped,   // a packet dropped: malformed (detail: the decode reason) or not from the peer
  kPacketLost,      // gap in the sequence numbers
  kDuplicate,       // sequence number seen before
  kReordered,       // sequence number older than the newest seen
  kWatchdog,        // arm side: no joint targets within the timeout: holding position
  kResumed,         // arm side: targets again after a watchdog hold
  kPeerSilent,      // no packet from a peer within its timeout
  kSpeedLimit,      // safety guard clamped a joint step to the speed limit
  kForceLimit,      // safety guard held the arm: predicted force above the limit
  kSensorStale,     // no capsule sample for this control tick: targets repeated
  kSensorLost,      // no capsule sample within the sensor timeout: clean stop
  kStop,            // the session ended (detail: why)
  kCount,
};
const char* EventKindName(EventKind kind);

class EventLog {
 public:
  EventLog() = default;  // counts only
  ~EventLog();
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  // Starts writing to path (header line first); false with *error set if it cannot.
  bool Open(const std::string& path, std::string* error);
  void Log(EventKind kind, double time, const std::string& detail);
  std::uint64_t count(EventKind kind) const { return counts_[static_cast<int>(kind)]; }
  std::uint64_t total() const;
  // "watchdog=2 packet-lost=5" for the kinds that occurred ("none" if none)
  std::string Summary() const;
  int max_lines_per_kind = 1000;

 private:
  std::FILE* file_ = nullptr;
  std::array<std::uint64_t, static_cast<int>(EventKind::kCount)> counts_{};
  double t0_ = 0;
};

// Seconds on the monotonic clock.
double MonotonicSeconds();
std::uint64_t MonotonicNanoseconds();

}  // namespace capsim::hardware
