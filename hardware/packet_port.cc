// Packet port: decode, sequence checks, counters (see packet_port.h).
#include "hardware/packet_port.h"

#include <cmath>
#include <utility>

namespace capsim::hardware {

std::uint64_t LinkStats::malformed() const {
  std::uint64_t n = 0;
  for (int k = 1; k < static_cast<int>(DecodeStatus::kCount); ++k) n += dropped[k];
  return n;
}

PacketPort::PacketPort(std::unique_ptr<DatagramChannel> channel, std::string name, EventLog* events)
    : channel_(std::move(channel)), name_(std::move(name)), events_(events) {}

bool PacketPort::Send(Packet* packet) {
  if (packet->header.type == MessageType::kHello) next_send_ = 0;  // numbering restarts
  packet->header.version = kProtocolVersion;
  packet->header.sequence = next_send_;
  packet->header.send_ns = MonotonicNanoseconds();
  std::uint8_t buf[kMaxPacketSize];
  const std::size_t n = Encode(*packet, buf, sizeof buf);
  if (n == 0) return false;
  ++next_send_;
  if (!channel_->Send(buf, n)) return false;
  ++stats_.sent;
  return true;
}

void PacketPort::Drop(DecodeStatus status, double time) {
  ++stats_.dropped[static_cast<int>(status)];
  if (events_) events_->Log(EventKind::kPacketDropped, time, name_ + ": " + DecodeStatusName(status));
}

bool PacketPort::Receive(Packet* packet, double timeout_s) {
  const double deadline = MonotonicSeconds() + timeout_s;
  std::uint8_t buf[kMaxPacketSize];
  const double nan = std::nan("");
  for (;;) {
    const double left = deadline - MonotonicSeconds();
    const long n = channel_->Receive(buf, sizeof buf, left);
    if (n < 0) return false;
    ++stats_.datagrams;
    // an oversized datagram was truncated by the channel: never parse the partial copy
    const DecodeStatus status = static_cast<std::size_t>(n) > sizeof buf
                                    ? DecodeStatus::kBadSize
                                    : Decode(buf, static_cast<std::size_t>(n), packet);
    if (status != DecodeStatus::kOk) {
      Drop(status, nan);
    } else if (!channel_->FromPeer() &&
               !(packet->header.type == MessageType::kHello && channel_->AcceptSender())) {
      ++stats_.foreign;
      if (events_) events_->Log(EventKind::kPacketDropped, nan, name_ + ": " + MessageTypeName(packet->header.type) + " from another sender than the peer");
    } else {
      const std::uint32_t seq = packet->header.sequence;
      const bool restart = packet->header.type == MessageType::kHello;
      if (restart || !has_last_) {
        if (events_ && restart) {
          events_->Log(EventKind::kConnected, packet->header.time, name_ + ": hello");
        }
        has_last_ = true;
        last_ = seq;
        ++stats_.accepted;
        return true;
      }
      // serial-number arithmetic (RFC 1982): correct across the 2^32 wrap
      const std::int32_t ahead = static_cast<std::int32_t>(seq - last_);
      if (ahead > 0) {
        if (ahead > 1) {
          stats_.lost += static_cast<std::uint64_t>(ahead - 1);
          if (events_) {
            events_->Log(EventKind::kPacketLost, packet->header.time,
                         name_ + ": " + std::to_string(ahead - 1) + " packet(s) before #" +
                             std::to_string(seq));
          }
        }
        last_ = seq;
        ++stats_.accepted;
        return true;
      }
      if (ahead == 0) {
        ++stats_.duplicates;
        if (events_) {
          events_->Log(EventKind::kDuplicate, packet->header.time,
                       name_ + ": #" + std::to_string(seq) + " again");
        }
      } else {
        ++stats_.reordered;
        if (events_) {
          events_->Log(EventKind::kReordered, packet->header.time,
                       name_ + ": #" + std::to_string(seq) + " after #" + std::to_string(last_));
        }
      }
    }
    // past the deadline the channel is only polled: what is queued is still read, without waiting
  }
}

}  // namespace capsim::hardware
