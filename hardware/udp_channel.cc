// UDP datagram channel (see udp_channel.h).
#include "hardware/udp_channel.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>

namespace capsim::hardware {

bool ResolveIpv4(const std::string& host, int port, sockaddr_in* out) {
  if (port < 0 || port > 65535) return false;
  std::memset(out, 0, sizeof *out);
  out->sin_family = AF_INET;
  out->sin_port = htons(static_cast<std::uint16_t>(port));
  if (host.empty() || host == "0.0.0.0") {
    out->sin_addr.s_addr = htonl(INADDR_ANY);
    return true;
  }
  if (inet_pton(AF_INET, host.c_str(), &out->sin_addr) == 1) return true;
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) return false;
  out->sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return true;
}

namespace {

double MonotonicNow() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string Where(const std::string& host, int port) { return host + ":" + std::to_string(port); }

}  // namespace

std::unique_ptr<UdpChannel> UdpChannel::Bind(const std::string& host, int port, std::string* error) {
  sockaddr_in addr;
  if (!ResolveIpv4(host, port, &addr)) {
    *error = Where(host, port) + ": expected an IPv4 host and a port in 0..65535";
    return nullptr;
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = std::string("socket: ") + std::strerror(errno);
    return nullptr;
  }
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    *error = Where(host, port) + ": " + std::strerror(errno);
    close(fd);
    return nullptr;
  }
  return std::unique_ptr<UdpChannel>(new UdpChannel(fd));
}

std::unique_ptr<UdpChannel> UdpChannel::Connect(const std::string& host, int port,
                                                std::string* error) {
  sockaddr_in addr;
  if (!ResolveIpv4(host, port, &addr) || port == 0) {
    *error = Where(host, port) + ": expected an IPv4 host and a port in 1..65535";
    return nullptr;
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = std::string("socket: ") + std::strerror(errno);
    return nullptr;
  }
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    *error = Where(host, port) + ": " + std::strerror(errno);
    close(fd);
    return nullptr;
  }
  auto channel = std::unique_ptr<UdpChannel>(new UdpChannel(fd));
  channel->connected_ = channel->has_peer_ = true;
  channel->peer_ = addr;
  return channel;
}

UdpChannel::~UdpChannel() {
  if (fd_ >= 0) close(fd_);
}

int UdpChannel::local_port() const {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  if (getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return -1;
  return ntohs(addr.sin_port);
}

bool UdpChannel::Send(const std::uint8_t* data, std::size_t size) {
  if (!has_peer_) return false;
  // a connected socket whose peer is not (yet) listening reports ECONNREFUSED from an earlier
  // datagram's ICMP answer: that is the peer's absence, not an error of this send
  const ssize_t n = connected_ ? send(fd_, data, size, 0)
                               : sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&peer_),
                                        sizeof peer_);
  return n == static_cast<ssize_t>(size);
}

long UdpChannel::Receive(std::uint8_t* data, std::size_t capacity, double timeout_s) {
  const double deadline = timeout_s > 0 ? MonotonicNow() + timeout_s : 0;
  for (;;) {
    const double left = timeout_s > 0 ? deadline - MonotonicNow() : 0;
    pollfd pfd{fd_, POLLIN, 0};
    const int r = poll(&pfd, 1, left <= 0 ? 0 : static_cast<int>(std::ceil(left * 1e3)));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return -1;
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    // MSG_TRUNC: the return value is the datagram's real size, so an oversized one is seen as such
    const ssize_t n = recvfrom(fd_, data, capacity, MSG_TRUNC, reinterpret_cast<sockaddr*>(&from),
                               &from_len);
    if (n < 0) {
      // ECONNREFUSED: an earlier send found no one at the peer's port (not started yet); that
      // error is consumed here and the wait goes on, rather than returning at once (a busy loop)
      if ((errno == ECONNREFUSED || errno == EINTR) && left > 0) continue;
      return -1;
    }
    last_from_ = from;
    return static_cast<long>(n);
  }
}

bool UdpChannel::FromPeer() const {
  if (connected_) return true;
  return has_peer_ && last_from_.sin_addr.s_addr == peer_.sin_addr.s_addr && last_from_.sin_port == peer_.sin_port;
}

bool UdpChannel::AcceptSender() {
  if (!connected_ && !has_peer_) {
    peer_ = last_from_;
    has_peer_ = true;
  }
  return FromPeer();
}

}  // namespace capsim::hardware
