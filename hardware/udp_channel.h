#pragma once
// DatagramChannel over a POSIX UDP socket (IPv4). Two roles:
//   Bind(host, port):    the arm / capsule side (capsim serve, or an adapter at the real arm): it
//                        waits at a known port; the sender of the first valid Hello becomes its
//                        peer (AcceptSender, called by packet_port.h), for the whole session: it
//                        answers that peer only, and datagrams from anyone else are marked
//                        (FromPeer false) for the receiver to drop, so that a third socket cannot
//                        divert the link;
//   Connect(host, port): the controller side (capsim-control): sends to host:port from an
//                        ephemeral port and accepts datagrams from that peer only (the kernel
//                        filters them).
#include <cstdint>
#include <memory>
#include <string>

#include <netinet/in.h>

#include "hardware/datagram_channel.h"

namespace capsim::hardware {

class UdpChannel : public DatagramChannel {
 public:
  // nullptr with *error set ("--robot-port 10000: Address already in use") on failure. port 0
  // binds an ephemeral port (local_port() tells which).
  static std::unique_ptr<UdpChannel> Bind(const std::string& host, int port, std::string* error);
  static std::unique_ptr<UdpChannel> Connect(const std::string& host, int port, std::string* error);
  ~UdpChannel() override;
  UdpChannel(const UdpChannel&) = delete;
  UdpChannel& operator=(const UdpChannel&) = delete;

  bool Send(const std::uint8_t* data, std::size_t size) override;
  long Receive(std::uint8_t* data, std::size_t capacity, double timeout_s) override;
  bool FromPeer() const override;
  bool AcceptSender() override;
  int local_port() const;
  bool has_peer() const { return has_peer_; }

 private:
  explicit UdpChannel(int fd) : fd_(fd) {}
  int fd_ = -1;
  bool connected_ = false;  // Connect: the kernel filters and addresses the peer
  bool has_peer_ = false;
  sockaddr_in peer_{};
  sockaddr_in last_from_{};  // the sender of the datagram the last Receive returned
};

// Resolves "127.0.0.1", "localhost" or a host name to an IPv4 address; false if it cannot.
bool ResolveIpv4(const std::string& host, int port, sockaddr_in* out);

}  // namespace capsim::hardware
