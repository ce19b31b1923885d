// PacketPort: malformed datagrams dropped and counted by reason, sequence checks (gap, duplicate,
// reordering), Hello restarting the numbering, events logged; UdpChannel over loopback, its peer
// bound by the first Hello and kept against a third socket.
#include "hardware/packet_port.h"

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "hardware/udp_channel.h"
#include "memory_channel.h"

namespace capsim::hardware {
namespace {

using testing::MakeChannelPair;

Packet State(double t) {
  Packet p;
  p.header.type = MessageType::kJointState;
  p.header.time = t;
  p.joint_state.joint_count = 2;
  p.joint_state.q = {0.5, -0.5};
  return p;
}

std::vector<std::uint8_t> Encoded(Packet p, std::uint32_t seq) {
  p.header.sequence = seq;
  std::vector<std::uint8_t> b(kMaxPacketSize);
  b.resize(Encode(p, b.data(), b.size()));
  return b;
}

TEST(PacketPort, SendNumbersPacketsAndReceiveAcceptsThemInOrder) {
  auto pair = MakeChannelPair();
  EventLog events;
  PacketPort tx(std::move(pair.a), "tx", nullptr), rx(std::move(pair.b), "rx", &events);
  for (int k = 0; k < 5; ++k) {
    Packet p = State(0.01 * k);
    ASSERT_TRUE(tx.Send(&p));
    EXPECT_EQ(p.header.sequence, static_cast<std::uint32_t>(k));
  }
  for (int k = 0; k < 5; ++k) {
    Packet p;
    ASSERT_TRUE(rx.Receive(&p, 1.0));
    EXPECT_EQ(p.header.sequence, static_cast<std::uint32_t>(k));
    EXPECT_EQ(p.header.time, 0.01 * k);
  }
  Packet p;
  EXPECT_FALSE(rx.Receive(&p, 0.01));  // nothing more: a timeout, not a packet
  EXPECT_EQ(rx.stats().accepted, 5u);
  EXPECT_EQ(events.total(), 0u);
}

TEST(PacketPort, DuplicatesReorderingAndGapsAreDroppedCountedAndLogged) {
  auto pair = MakeChannelPair();
  EventLog events;
  PacketPort rx(std::move(pair.b), "rx", &events);
  // arrival order: 0 1 1 (dup) 4 (2, 3 lost) 3 (late) 5
  for (std::uint32_t seq : {0u, 1u, 1u, 4u, 3u, 5u}) {
    const std::vector<std::uint8_t> b = Encoded(State(seq), seq);
    pair.a->Send(b.data(), b.size());
  }
  std::vector<std::uint32_t> accepted;
  Packet p;
  while (rx.Receive(&p, 0.05)) accepted.push_back(p.header.sequence);
  EXPECT_EQ(accepted, (std::vector<std::uint32_t>{0, 1, 4, 5}));
  EXPECT_EQ(rx.stats().duplicates, 1u);
  EXPECT_EQ(rx.stats().reordered, 1u);
  EXPECT_EQ(rx.stats().lost, 2u);
  EXPECT_EQ(events.count(EventKind::kDuplicate), 1u);
  EXPECT_EQ(events.count(EventKind::kReordered), 1u);
  EXPECT_EQ(events.count(EventKind::kPacketLost), 1u);  // one gap event naming 2 packets
}

TEST(PacketPort, SequenceChecksWorkAcrossTheWrap) {
  auto pair = MakeChannelPair();
  PacketPort rx(std::move(pair.b), "rx", nullptr);
  for (std::uint32_t seq : {0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 0xFFFFFFFFu, 1u}) {
    const std::vector<std::uint8_t> b = Encoded(State(0), seq);
    pair.a->Send(b.data(), b.size());
  }
  int n = 0;
  Packet p;
  while (rx.Receive(&p, 0.05)) ++n;
  EXPECT_EQ(n, 4);  // the second 0xFFFFFFFF is older than 0
  EXPECT_EQ(rx.stats().reordered, 1u);
  EXPECT_EQ(rx.stats().lost, 0u);
}

TEST(PacketPort, HelloRestartsTheNumbering) {
  auto pair = MakeChannelPair();
  EventLog events;
  PacketPort rx(std::move(pair.b), "rx", &events);
  Packet hello;
  hello.header.type = MessageType::kHello;
  for (const auto& b : {Encoded(State(0), 100), Encoded(hello, 0), Encoded(State(0), 1)}) {
    pair.a->Send(b.data(), b.size());
  }
  int n = 0;
  Packet p;
  while (rx.Receive(&p, 0.05)) ++n;
  EXPECT_EQ(n, 3);  // a restarted peer is heard again, not dropped as "older"
  EXPECT_EQ(events.count(EventKind::kConnected), 1u);
}

TEST(PacketPort, MalformedDatagramsAreCountedByReason) {
  auto pair = MakeChannelPair();
  EventLog events;
  PacketPort rx(std::move(pair.b), "rx", &events);
  std::vector<std::uint8_t> good = Encoded(State(0), 7);
  std::vector<std::vector<std::uint8_t>> bad;
  bad.push_back({1, 2, 3});                           // too short
  bad.push_back(good), bad.back()[0] = 0;             // magic
  bad.push_back(good), bad.back()[4] = 9;             // version
  bad.push_back(good), bad.back()[6] = 99;            // type
  bad.push_back(good), bad.back().pop_back();         // size
  bad.push_back(good), bad.back()[35] = 0x7F;         // joint count 0x7F000002 (CRC resealed)
  {
    std::vector<std::uint8_t>& b = bad.back();
    const std::uint32_t crc = Crc32(b.data(), b.size() - 4);
    for (int i = 0; i < 4; ++i) b[b.size() - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  }
  bad.push_back(good), bad.back()[40] ^= 1;           // a flipped bit: checksum
  bad.push_back(std::vector<std::uint8_t>(4000, 0x5A));  // oversized garbage (truncated read)
  for (const auto& b : bad) pair.a->Send(b.data(), b.size());
  pair.a->Send(good.data(), good.size());
  Packet p;
  ASSERT_TRUE(rx.Receive(&p, 0.5));  // the good one still gets through
  EXPECT_EQ(p.header.sequence, 7u);
  const LinkStats& s = rx.stats();
  EXPECT_EQ(s.dropped[static_cast<int>(DecodeStatus::kTooShort)], 1u);
  EXPECT_EQ(s.dropped[static_cast<int>(DecodeStatus::kBadMagic)], 1u);
  EXPECT_EQ(s.dropped[static_cast<int>(DecodeStatus::kBadVersion)], 1u);
  EXPECT_EQ(s.dropped[static_cast<int>(DecodeStatus::kBadType)], 1u);
  // the short one and the oversized garbage (never parsed: longer than the receive buffer)
  EXPECT_EQ(s.dropped[static_cast<int>(DecodeStatus::kBadSize)], 2u);
  EXPECT_EQ(s.dropped[static_cast<int>(DecodeStatus::kBadCount)], 1u);
  EXPECT_EQ(s.dropped[static_cast<int>(DecodeStatus::kBadChecksum)], 1u);
  EXPECT_EQ(s.malformed(), 8u);
  EXPECT_EQ(events.count(EventKind::kPacketDropped), 8u);
  EXPECT_EQ(s.datagrams, 9u);
}

TEST(UdpChannel, LoopbackRoundTripAndPeerBinding) {
  std::string error;
  auto server = UdpChannel::Bind("127.0.0.1", 0, &error);
  ASSERT_TRUE(server) << error;
  const int port = server->local_port();
  ASSERT_GT(port, 0);
  std::uint8_t buf[64];
  EXPECT_FALSE(server->Send(buf, 1));  // no peer yet
  auto client = UdpChannel::Connect("localhost", port, &error);
  ASSERT_TRUE(client) << error;
  const std::uint8_t msg[] = {1, 2, 3, 4};
  ASSERT_TRUE(client->Send(msg, 4));
  ASSERT_EQ(server->Receive(buf, sizeof buf, 1.0), 4);
  EXPECT_EQ(0, std::memcmp(buf, msg, 4));
  EXPECT_FALSE(server->FromPeer());    // a datagram alone binds nothing
  EXPECT_FALSE(server->Send(msg, 3));
  EXPECT_TRUE(server->AcceptSender());  // (a valid Hello, for the packet port)
  EXPECT_TRUE(server->FromPeer());
  ASSERT_TRUE(server->Send(msg, 3));
  ASSERT_EQ(client->Receive(buf, sizeof buf, 1.0), 3);
  EXPECT_EQ(client->Receive(buf, sizeof buf, 0.01), -1);
  // an oversized datagram reports its real size
  std::vector<std::uint8_t> big(1000, 7);
  ASSERT_TRUE(client->Send(big.data(), big.size()));
  EXPECT_EQ(server->Receive(buf, sizeof buf, 1.0), 1000);
}

// A third socket on the same machine floods the bound side's port with garbage and with
// well-formed Hellos (and joint targets) once the controller's Hello has bound the link: nothing
// it sends is accepted, every reply still goes to the controller, and its packets are counted as
// foreign.
TEST(UdpChannel, AThirdSocketCannotTakeOverTheLink) {
  std::string error;
  auto bound = UdpChannel::Bind("127.0.0.1", 0, &error);
  ASSERT_TRUE(bound) << error;
  const int port = bound->local_port();
  PacketPort server(std::move(bound), "robot", nullptr);
  PacketPort controller(UdpChannel::Connect("127.0.0.1", port, &error), "controller", nullptr);
  auto attacker = UdpChannel::Connect("127.0.0.1", port, &error);
  ASSERT_TRUE(attacker) << error;
  Packet hello;
  hello.header.type = MessageType::kHello;
  hello.hello.dof = 2;
  ASSERT_TRUE(controller.Send(&hello));
  Packet got;
  ASSERT_TRUE(server.Receive(&got, 1.0));
  EXPECT_EQ(got.header.type, MessageType::kHello);
  Packet targets;
  targets.header.type = MessageType::kJointTargets;
  targets.targets.joint_count = 2;
  for (int round = 0; round < 50; ++round) {
    const std::uint8_t garbage[] = {0x43, 0x53, 0x49, 0x4D, 9, 9, 9};
    ASSERT_TRUE(attacker->Send(garbage, sizeof garbage));
    const std::vector<std::uint8_t> h = Encoded(hello, 0), t = Encoded(targets, 1 + round);
    ASSERT_TRUE(attacker->Send(h.data(), h.size()));
    ASSERT_TRUE(attacker->Send(t.data(), t.size()));
    // the server hears nothing of it; its state reply reaches the controller
    EXPECT_FALSE(server.Receive(&got, 0.005)) << round;
    Packet state = State(0.01 * round);
    ASSERT_TRUE(server.Send(&state));
    ASSERT_TRUE(controller.Receive(&got, 1.0)) << round;
    EXPECT_EQ(got.header.type, MessageType::kJointState);
  }
  EXPECT_EQ(server.stats().foreign, 100u);  // the Hellos and the targets
  EXPECT_EQ(server.stats().malformed(), 50u);
  EXPECT_EQ(server.stats().accepted, 1u);   // the controller's Hello
  std::uint8_t buf[kMaxPacketSize];
  EXPECT_EQ(attacker->Receive(buf, sizeof buf, 0.05), -1);  // nothing was diverted to it
}

TEST(UdpChannel, BadAddressesAreReportedNotThrown) {
  std::string error;
  EXPECT_FALSE(UdpChannel::Bind("127.0.0.1", 70000, &error));
  EXPECT_NE(error.find("70000"), std::string::npos);
  EXPECT_FALSE(UdpChannel::Connect("no.such.host.invalid", 1234, &error));
  auto a = UdpChannel::Bind("127.0.0.1", 0, &error);
  ASSERT_TRUE(a);
  EXPECT_FALSE(UdpChannel::Bind("127.0.0.1", a->local_port(), &error));  // in use
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace capsim::hardware
