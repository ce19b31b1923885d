#pragma once
// One datagram link (UDP in practice): the layer under the packet protocol, an interface so that
// tests can put a fault-injecting wrapper (fault_injecting_channel.h) between the two ends.
#include <cstddef>
#include <cstdint>

namespace capsim::hardware {

class DatagramChannel {
 public:
  virtual ~DatagramChannel() = default;
  // Sends one datagram to the peer; false if there is no peer yet or the send failed.
  virtual bool Send(const std::uint8_t* data, std::size_t size) = 0;
  // Waits up to timeout_s (<= 0: only what is already there) for one datagram, copies at most
  // capacity bytes of it into data and returns its full size (> capacity: it was truncated), or
  // -1 when nothing arrived.
  virtual long Receive(std::uint8_t* data, std::size_t capacity, double timeout_s) = 0;
  // Whether the datagram the last Receive returned came from the peer (a channel with one fixed
  // peer: always). A receiver acts only on the peer's packets (packet_port.h).
  virtual bool FromPeer() const { return true; }
  // A valid Hello arrived: binds the last datagram's sender as the peer if there is none yet.
  // True if that sender is (now) the peer; a Hello from anyone else once a peer is bound: false.
  virtual bool AcceptSender() { return true; }
};

}  // namespace capsim::hardware
