#pragma once
// Typed packets over one DatagramChannel, with the checks every receiver needs: malformed
// datagrams are dropped and counted by reason (protocol.h DecodeStatus), and sequence numbers
// are checked: a packet whose number is not newer than the newest accepted one is a duplicate
// or arrived out of order and is dropped (a control loop wants the newest state only); a jump
// counts the packets lost in between. A Hello restarts the numbering (a restarted peer). Only the
// channel's peer is heard (DatagramChannel::FromPeer): a packet from anyone else is dropped and
// counted as foreign, but a Hello while there is no peer binds its sender (AcceptSender). Every
// drop and gap is an EventLog event. Send numbers its packets and stamps the send time.
#include <cstdint>
#include <memory>
#include <string>

#include "hardware/datagram_channel.h"
#include "hardware/event_log.h"
#include "hardware/protocol.h"

namespace capsim::hardware {

struct LinkStats {
  std::uint64_t sent = 0;
  std::uint64_t datagrams = 0;   // received, before any check
  std::uint64_t accepted = 0;
  std::uint64_t dropped[static_cast<int>(DecodeStatus::kCount)] = {};  // by decode status
  std::uint64_t duplicates = 0;  // same sequence number as an accepted packet
  std::uint64_t reordered = 0;   // older than the newest accepted packet
  std::uint64_t lost = 0;        // sequence numbers skipped
  std::uint64_t foreign = 0;     // well-formed, but not from the peer: dropped
  std::uint64_t malformed() const;
};

class PacketPort {
 public:
  // name appears in events ("robot", "sensor"); events may be nullptr (counts only).
  PacketPort(std::unique_ptr<DatagramChannel> channel, std::string name, EventLog* events);

  // Sends packet (header.type and the payload set by the caller): sequence number and send time
  // are filled in here. false if the channel has no peer yet or the send failed.
  bool Send(Packet* packet);
  // Waits up to timeout_s (<= 0: poll once) for the next accepted packet; false if none came.
  bool Receive(Packet* packet, double timeout_s);

  const LinkStats& stats() const { return stats_; }
  const std::string& name() const { return name_; }
  DatagramChannel* channel() { return channel_.get(); }

 private:
  void Drop(DecodeStatus status, double time);
  std::unique_ptr<DatagramChannel> channel_;
  std::string name_;
  EventLog* events_;
  LinkStats stats_;
  std::uint32_t next_send_ = 0;
  bool has_last_ = false;
  std::uint32_t last_ = 0;  // newest accepted sequence number
};

}  // namespace capsim::hardware
