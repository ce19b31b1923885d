// Protocol v2: round trips bit for bit, the documented byte layout, and rejection (with the right
// reason) of every malformed datagram: wrong magic, version, type, sizes, counts, values.
#include "hardware/protocol.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace capsim::hardware {
namespace {

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, 8);
  return b;
}

// Awkward doubles: their bits must survive (round-trip through text would lose some).
const double kOdd[] = {0.1, -0.0, 1e-310 /* subnormal */, 6.02214076e23, -1.0 / 3.0,
                       std::numeric_limits<double>::max(), 3.141592653589793, -2.5e-17};

Packet MakePacket(MessageType type) {
  Packet p;
  p.header.type = type;
  p.header.sequence = 0xA1B2C3D4u;
  p.header.time = 12.345678901234567;
  p.header.send_ns = 0x0102030405060708ull;
  p.hello.dof = 6;
  p.hello.role = 2;
  p.joint_state.joint_count = 6;
  p.joint_state.flags = JointState::kHolding;
  for (int i = 0; i < kMaxJoints; ++i) p.joint_state.q[i] = kOdd[(i + 5) % 8];
  JointTargets& t = p.targets;
  t.joint_count = 7;
  t.reply_to = 77;
  t.status = 3;
  t.flags = JointTargets::kForceLimited | JointTargets::kSafetySpeed;
  for (int i = 0; i < kMaxJoints; ++i) t.q_cmd[i] = kOdd[(i + 3) % 8];
  t.p_filtered = {0.1, 0.2, std::nan("")};  // diagnostics may be NaN (filter not started)
  t.h_filtered = {1, 0, 0};
  t.force = {-0.0, 1e-310, 5};
  t.torque = {1, 2, 3};
  std::strcpy(t.message.data(), "force limit: predicted |f| at or above control.max_force");
  t.estimate_status = 5;  // no-convergence: the estimate may be NaN
  t.estimate_p = {kOdd[7], std::nan(""), -0.0};
  t.estimate_h = {kOdd[2], kOdd[3], kOdd[6]};
  p.pose.p = {0.2, -0.0, 0.02};
  p.pose.h = {kOdd[4], kOdd[5], kOdd[6]};
  p.sensors.B_H[0] = {1e-3, -2e-3, 3e-3};
  p.sensors.B_H[1] = {kOdd[0], kOdd[1], kOdd[2]};
  p.sensors.saturated = 2;
  p.sensors.accel_I = {0, 0, 9.81};
  p.sensors.gyro_I = {1e-4, -1e-4, 0.5};
  return p;
}

std::vector<std::uint8_t> Bytes(const Packet& p) {
  std::vector<std::uint8_t> buf(kMaxPacketSize);
  const std::size_t n = Encode(p, buf.data(), buf.size());
  buf.resize(n);
  return buf;
}

const MessageType kTypes[] = {MessageType::kHello,       MessageType::kJointState,
                              MessageType::kJointTargets, MessageType::kCapsulePose,
                              MessageType::kSensorFrame,  MessageType::kBye};

TEST(Protocol, EveryTypeRoundTripsBitForBit) {
  for (MessageType type : kTypes) {
    const Packet in = MakePacket(type);
    const std::vector<std::uint8_t> bytes = Bytes(in);
    ASSERT_EQ(bytes.size(), kHeaderSize + PayloadSize(type) + 4) << MessageTypeName(type);
    Packet out;
    ASSERT_EQ(Decode(bytes.data(), bytes.size(), &out), DecodeStatus::kOk) << MessageTypeName(type);
    EXPECT_EQ(out.header.type, type);
    EXPECT_EQ(out.header.sequence, in.header.sequence);
    EXPECT_EQ(Bits(out.header.time), Bits(in.header.time));
    EXPECT_EQ(out.header.send_ns, in.header.send_ns);
    // decoding then encoding again gives the same bytes: every field made the trip
    EXPECT_EQ(Bytes(out), bytes) << MessageTypeName(type);
  }
  Packet out;
  const std::vector<std::uint8_t> b = Bytes(MakePacket(MessageType::kJointTargets));
  ASSERT_EQ(Decode(b.data(), b.size(), &out), DecodeStatus::kOk);
  for (int i = 0; i < kMaxJoints; ++i) EXPECT_EQ(Bits(out.targets.q_cmd[i]), Bits(kOdd[(i + 3) % 8]));
  EXPECT_TRUE(std::isnan(out.targets.p_filtered[2]));
  EXPECT_EQ(Bits(out.targets.force[0]), Bits(-0.0));
  EXPECT_STREQ(out.targets.message.data(), MakePacket(MessageType::kJointTargets).targets.message.data());
  EXPECT_EQ(out.targets.estimate_status, 5);
  EXPECT_EQ(Bits(out.targets.estimate_p[0]), Bits(kOdd[7]));
  EXPECT_TRUE(std::isnan(out.targets.estimate_p[1]));
  EXPECT_EQ(Bits(out.targets.estimate_p[2]), Bits(-0.0));
  EXPECT_EQ(Bits(out.targets.estimate_h[1]), Bits(kOdd[3]));
  // the appended v2 fields sit where docs/hardware.md's table puts them (after the message text)
  std::int32_t status;
  std::memcpy(&status, b.data() + 32 + 240, 4);  // host order: the test machine is little-endian
  EXPECT_EQ(status, 5);
  double p0;
  std::memcpy(&p0, b.data() + 32 + 248, 8);
  EXPECT_EQ(Bits(p0), Bits(kOdd[7]));
  double h2;
  std::memcpy(&h2, b.data() + 32 + 272 + 16, 8);
  EXPECT_EQ(Bits(h2), Bits(kOdd[6]));
}

TEST(Protocol, HeaderLayoutIsLittleEndianAsDocumented) {
  const std::vector<std::uint8_t> b = Bytes(MakePacket(MessageType::kJointState));
  ASSERT_EQ(b.size(), 32u + 72u + 4u);
  const std::uint8_t magic[] = {0x43, 0x53, 0x49, 0x4D};  // "CSIM"
  EXPECT_EQ(0, std::memcmp(b.data(), magic, 4));
  EXPECT_EQ(b[4], 2);  // version 2
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[6], 2);  // joint-state
  EXPECT_EQ(b[8], 72);  // payload size
  EXPECT_EQ(b[12], 0xD4);  // sequence, least significant byte first
  EXPECT_EQ(b[15], 0xA1);
  EXPECT_EQ(b[24], 0x08);  // send time
  EXPECT_EQ(b[31], 0x01);
  std::uint64_t time_bits = 0;
  for (int i = 0; i < 8; ++i) time_bits |= static_cast<std::uint64_t>(b[16 + i]) << (8 * i);
  EXPECT_EQ(time_bits, Bits(12.345678901234567));
  EXPECT_EQ(b[32], 6);  // joint count
  std::uint64_t q0 = 0;
  for (int i = 0; i < 8; ++i) q0 |= static_cast<std::uint64_t>(b[40 + i]) << (8 * i);
  EXPECT_EQ(q0, Bits(kOdd[5]));
}

TEST(Protocol, PayloadSizesAreTheDocumentedOnes) {
  EXPECT_EQ(PayloadSize(MessageType::kHello), 8u);
  EXPECT_EQ(PayloadSize(MessageType::kJointState), 72u);
  EXPECT_EQ(PayloadSize(MessageType::kJointTargets), 296u);  // v1: 240
  EXPECT_EQ(PayloadSize(MessageType::kCapsulePose), 48u);
  EXPECT_EQ(PayloadSize(MessageType::kSensorFrame), 104u);
  EXPECT_EQ(PayloadSize(MessageType::kBye), 0u);
  for (MessageType t : kTypes) EXPECT_LE(PacketSize(t), kMaxPacketSize);
}

DecodeStatus DecodeBytes(const std::vector<std::uint8_t>& b) {
  Packet p;
  return Decode(b.data(), b.size(), &p);
}

// Writes v little-endian at bytes [at, at + 4) of b, which must hold them (a test that edits past
// the packet's end fails here rather than writing out of bounds).
void PutU32(std::vector<std::uint8_t>* b, std::size_t at, std::uint32_t v) {
  ASSERT_LE(at + 4, b->size()) << "edit at byte " << at;
  for (int i = 0; i < 4; ++i) (*b)[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// A valid CRC over an edited packet, so the edit itself is what Decode sees.
std::vector<std::uint8_t> Resealed(std::vector<std::uint8_t> b) {
  PutU32(&b, b.size() - 4, Crc32(b.data(), b.size() - 4));
  return b;
}

TEST(Protocol, Crc32IsTheStandardOne) {
  const char* check = "123456789";  // the CRC-32 check value of every CRC catalogue
  EXPECT_EQ(Crc32(reinterpret_cast<const std::uint8_t*>(check), 9), 0xCBF43926u);
  EXPECT_EQ(Crc32(nullptr, 0), 0u);
}

TEST(Protocol, AnyFlippedBitFailsTheChecksum) {
  const std::vector<std::uint8_t> good = Bytes(MakePacket(MessageType::kJointTargets));
  // CRC-32 detects every single-bit error; bits of the header checked before the CRC (magic,
  // version, type, size) are reported as such
  for (std::size_t i = 16; i < good.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<std::uint8_t> b = good;
      b[i] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_EQ(DecodeBytes(b), DecodeStatus::kBadChecksum) << i << ":" << bit;
    }
  }
}

TEST(Protocol, MalformedPacketsAreRejectedWithTheirReason) {
  const std::vector<std::uint8_t> good = Bytes(MakePacket(MessageType::kJointState));
  EXPECT_EQ(DecodeBytes(good), DecodeStatus::kOk);
  {
    std::vector<std::uint8_t> b = good;
    b[0] ^= 0xFF;
    EXPECT_EQ(DecodeBytes(b), DecodeStatus::kBadMagic);
  }
  {
    std::vector<std::uint8_t> b = good;
    b[4] = 1;  // a version-1 peer (joint-targets 56 bytes shorter)
    EXPECT_EQ(DecodeBytes(b), DecodeStatus::kBadVersion);
    b[4] = 3;  // a newer one
    EXPECT_EQ(DecodeBytes(b), DecodeStatus::kBadVersion);
  }
  for (std::uint16_t type : {0, 7, 0xFFFF}) {
    std::vector<std::uint8_t> b = good;
    b[6] = static_cast<std::uint8_t>(type), b[7] = static_cast<std::uint8_t>(type >> 8);
    EXPECT_EQ(DecodeBytes(b), DecodeStatus::kBadType) << type;
  }
  {
    std::vector<std::uint8_t> b = good;
    PutU32(&b, 8, 0xFFFFFFFFu);  // huge payload size field
    EXPECT_EQ(DecodeBytes(b), DecodeStatus::kBadSize);
  }
  {
    std::vector<std::uint8_t> b = good;
    b.push_back(0);  // one byte too many
    EXPECT_EQ(DecodeBytes(b), DecodeStatus::kBadSize);
  }
  {
    std::vector<std::uint8_t> b = good;
    PutU32(&b, 32, 0xFFFFFFFFu);  // huge joint count, with a valid CRC
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kBadCount);
    EXPECT_EQ(DecodeBytes(b), DecodeStatus::kBadChecksum);  // the same without
    PutU32(&b, 32, kMaxJoints + 1);
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kBadCount);
  }
  {
    std::vector<std::uint8_t> b = good;
    const double nan = std::nan("");
    std::memcpy(b.data() + 40, &nan, 8);  // q[0] (host order: the test machine is little-endian)
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kBadValue);
  }
  {
    std::vector<std::uint8_t> b = good;
    PutU32(&b, 36, 0x80u);  // unknown flag bit
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kBadValue);
  }
  {
    std::vector<std::uint8_t> b = Bytes(MakePacket(MessageType::kJointTargets));
    b[32 + 176 + 63] = 'x';  // message text without its terminating NUL
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kBadValue);
  }
  {
    const std::vector<std::uint8_t> t = Bytes(MakePacket(MessageType::kJointTargets));
    std::vector<std::uint8_t> b = t;
    PutU32(&b, 32 + 240, static_cast<std::uint32_t>(-2));  // estimate status below kNoEstimate
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kBadValue);
    PutU32(&b, 32 + 240, static_cast<std::uint32_t>(JointTargets::kNoEstimate));
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kOk);
    PutU32(&b, 32 + 240, 256);  // above the code range
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kBadValue);
    b = t;
    PutU32(&b, 32 + 244, 1);  // the reserved word after it
    EXPECT_EQ(DecodeBytes(Resealed(b)), DecodeStatus::kBadValue);
  }
  EXPECT_EQ(DecodeBytes({}), DecodeStatus::kTooShort);
  Packet p;
  EXPECT_EQ(Decode(nullptr, 100, &p), DecodeStatus::kTooShort);
}

TEST(Protocol, EveryTruncationAndExtensionIsRejected) {
  for (MessageType type : kTypes) {
    const std::vector<std::uint8_t> good = Bytes(MakePacket(type));
    for (std::size_t n = 0; n < good.size(); ++n) {
      // a copy of exactly n bytes: a read past it would be caught by ASan in the fuzz build
      const std::vector<std::uint8_t> cut(good.begin(), good.begin() + n);
      EXPECT_NE(DecodeBytes(cut), DecodeStatus::kOk) << MessageTypeName(type) << " " << n;
    }
    std::vector<std::uint8_t> longer = good;
    longer.resize(good.size() + 8, 0);
    longer = Resealed(longer);
    EXPECT_EQ(DecodeBytes(longer), DecodeStatus::kBadSize);
  }
}

TEST(Protocol, EncodeRefusesWhatCouldNotBeDecoded) {
  Packet p = MakePacket(MessageType::kJointState);
  std::uint8_t buf[kMaxPacketSize];
  EXPECT_EQ(Encode(p, buf, PacketSize(MessageType::kJointState) - 1), 0u);  // one byte short
  p.joint_state.joint_count = kMaxJoints + 1;
  EXPECT_EQ(Encode(p, buf, sizeof buf), 0u);
  p.header.type = static_cast<MessageType>(42);
  EXPECT_EQ(Encode(p, buf, sizeof buf), 0u);
}

}  // namespace
}  // namespace capsim::hardware
