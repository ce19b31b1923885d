// Packet encoding and decoding (see protocol.h). Payload layouts (offsets from the payload start):
//   Hello (8):         0 u32 dof, 4 u32 role
//   JointState (72):   0 u32 joint_count, 4 u32 flags, 8 f64 q[8]
//   JointTargets (296): 0 u32 joint_count, 4 u32 reply_to, 8 i32 status, 12 u32 flags,
//                      16 f64 q_cmd[8], 80 f64 p_filtered[3], 104 f64 h_filtered[3],
//                      128 f64 force[3], 152 f64 torque[3], 176 char message[64],
//                      240 i32 estimate_status, 244 u32 0, 248 f64 estimate_p[3],
//                      272 f64 estimate_h[3]
//   CapsulePose (48):  0 f64 p[3], 24 f64 h[3]
//   SensorFrame (104): 0 f64 B_H0[3], 24 f64 B_H1[3], 48 u32 saturated, 52 u32 0,
//                      56 f64 accel[3], 80 f64 gyro[3]
//   Bye (0)
// then the CRC-32 of everything before it.
// Byte order is fixed (little-endian) by writing bytes explicitly, so the code is correct on any
// host; a double travels as its 64 IEEE bits (std::memcpy to uint64), i.e. bit for bit.
#include "hardware/protocol.h"

#include <cmath>
#include <cstring>

namespace capsim::hardware {
namespace {

constexpr std::size_t kHelloSize = 8, kJointStateSize = 72, kTargetsSize = 296, kPoseSize = 48,
                      kSensorSize = 104;
constexpr std::uint32_t kTargetFlagMask = (1u << 9) - 1;  // JointTargets::kJointLimited .. kSensorStale

// Bounds-checked little-endian writer / reader over a fixed buffer.
class Writer {
 public:
  Writer(std::uint8_t* buf, std::size_t cap) : buf_(buf), cap_(cap) {}
  void U16(std::uint16_t v) { Bytes(v, 2); }
  void U32(std::uint32_t v) { Bytes(v, 4); }
  void U64(std::uint64_t v) { Bytes(v, 8); }
  void I32(std::int32_t v) { U32(static_cast<std::uint32_t>(v)); }
  void F64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    U64(bits);
  }
  void Vec(const Vec3& v) { for (double x : v) F64(x); }
  void Raw(const char* p, std::size_t n) {
    if (!Fits(n)) return;
    std::memcpy(buf_ + pos_, p, n);
    pos_ += n;
  }
  bool ok() const { return ok_; }
  std::size_t pos() const { return pos_; }

 private:
  bool Fits(std::size_t n) {
    if (!ok_ || n > cap_ - pos_) return ok_ = false;
    return true;
  }
  void Bytes(std::uint64_t v, int n) {
    if (!Fits(static_cast<std::size_t>(n))) return;
    for (int i = 0; i < n; ++i) buf_[pos_++] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::uint8_t* buf_;
  std::size_t cap_, pos_ = 0;
  bool ok_ = true;
};

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint16_t U16() { return static_cast<std::uint16_t>(Bytes(2)); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(Bytes(4)); }
  std::uint64_t U64() { return Bytes(8); }
  std::int32_t I32() { return static_cast<std::int32_t>(U32()); }
  double F64() {
    const std::uint64_t bits = U64();
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  void Vec(Vec3* v) { for (double& x : *v) x = F64(); }
  void Raw(char* p, std::size_t n) {
    if (!ok_ || n > size_ - pos_) {
      ok_ = false;
      std::memset(p, 0, n);
      return;
    }
    std::memcpy(p, data_ + pos_, n);
    pos_ += n;
  }
  bool ok() const { return ok_; }

 private:
  std::uint64_t Bytes(int n) {
    if (!ok_ || static_cast<std::size_t>(n) > size_ - pos_) {
      ok_ = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(data_[pos_++]) << (8 * i);
    return v;
  }
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  bool ok_ = true;
};

bool FiniteJoints(const std::array<double, kMaxJoints>& q, std::uint32_t n) {
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!std::isfinite(q[i])) return false;
  }
  return true;
}

}  // namespace

std::uint32_t Crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

bool IsKnownType(std::uint16_t type) { return type >= 1 && type <= 6; }

std::size_t PayloadSize(MessageType type) {
  switch (type) {
    case MessageType::kHello: return kHelloSize;
    case MessageType::kJointState: return kJointStateSize;
    case MessageType::kJointTargets: return kTargetsSize;
    case MessageType::kCapsulePose: return kPoseSize;
    case MessageType::kSensorFrame: return kSensorSize;
    case MessageType::kBye: return 0;
  }
  return 0;
}

const char* MessageTypeName(MessageType type) {
  switch (type) {
    case MessageType::kHello: return "hello";
    case MessageType::kJointState: return "joint-state";
    case MessageType::kJointTargets: return "joint-targets";
    case MessageType::kCapsulePose: return "capsule-pose";
    case MessageType::kSensorFrame: return "sensor-frame";
    case MessageType::kBye: return "bye";
  }
  return "unknown";
}

const char* DecodeStatusName(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kTooShort: return "too-short";
    case DecodeStatus::kBadMagic: return "bad-magic";
    case DecodeStatus::kBadVersion: return "bad-version";
    case DecodeStatus::kBadType: return "bad-type";
    case DecodeStatus::kBadSize: return "bad-size";
    case DecodeStatus::kBadChecksum: return "bad-checksum";
    case DecodeStatus::kBadCount: return "bad-count";
    case DecodeStatus::kBadValue: return "bad-value";
    case DecodeStatus::kCount: break;
  }
  return "unknown";
}

std::size_t Encode(const Packet& p, std::uint8_t* buf, std::size_t capacity) {
  const MessageType type = p.header.type;
  if (!IsKnownType(static_cast<std::uint16_t>(type))) return 0;
  const std::size_t payload = PayloadSize(type);
  if (capacity < kHeaderSize + payload + kTrailerSize) return 0;
  Writer w(buf, kHeaderSize + payload + kTrailerSize);
  w.U32(kMagic);
  w.U16(p.header.version);
  w.U16(static_cast<std::uint16_t>(type));
  w.U32(static_cast<std::uint32_t>(payload));
  w.U32(p.header.sequence);
  w.F64(p.header.time);
  w.U64(p.header.send_ns);
  switch (type) {
    case MessageType::kHello:
      w.U32(p.hello.dof);
      w.U32(p.hello.role);
      break;
    case MessageType::kJointState:
      if (p.joint_state.joint_count > kMaxJoints) return 0;
      w.U32(p.joint_state.joint_count);
      w.U32(p.joint_state.flags);
      for (double q : p.joint_state.q) w.F64(q);
      break;
    case MessageType::kJointTargets: {
      const JointTargets& t = p.targets;
      if (t.joint_count > kMaxJoints) return 0;
      w.U32(t.joint_count);
      w.U32(t.reply_to);
      w.I32(t.status);
      w.U32(t.flags);
      for (double q : t.q_cmd) w.F64(q);
      w.Vec(t.p_filtered), w.Vec(t.h_filtered), w.Vec(t.force), w.Vec(t.torque);
      std::array<char, kMessageTextSize> text = t.message;
      text.back() = '\0';  // always terminated on the wire
      w.Raw(text.data(), text.size());
      w.I32(t.estimate_status);
      w.U32(0);
      w.Vec(t.estimate_p), w.Vec(t.estimate_h);
      break;
    }
    case MessageType::kCapsulePose:
      w.Vec(p.pose.p), w.Vec(p.pose.h);
      break;
    case MessageType::kSensorFrame:
      w.Vec(p.sensors.B_H[0]), w.Vec(p.sensors.B_H[1]);
      w.U32(p.sensors.saturated);
      w.U32(0);
      w.Vec(p.sensors.accel_I), w.Vec(p.sensors.gyro_I);
      break;
    case MessageType::kBye:
      break;
  }
  if (!w.ok() || w.pos() != kHeaderSize + payload) return 0;
  w.U32(Crc32(buf, kHeaderSize + payload));
  return w.ok() ? w.pos() : 0;
}

DecodeStatus Decode(const std::uint8_t* data, std::size_t size, Packet* out) {
  if (data == nullptr || size < kHeaderSize) return DecodeStatus::kTooShort;
  Reader r(data, size);
  if (r.U32() != kMagic) return DecodeStatus::kBadMagic;
  out->header.version = r.U16();
  if (out->header.version != kProtocolVersion) return DecodeStatus::kBadVersion;
  const std::uint16_t type = r.U16();
  if (!IsKnownType(type)) return DecodeStatus::kBadType;
  out->header.type = static_cast<MessageType>(type);
  const std::uint32_t payload = r.U32();
  // both the size field and the datagram must match the type's fixed size: a huge size field
  // is rejected here, before anything is read past the header
  if (payload != PayloadSize(out->header.type) || size != kHeaderSize + payload + kTrailerSize) {
    return DecodeStatus::kBadSize;
  }
  {
    Reader crc(data + kHeaderSize + payload, kTrailerSize);
    if (crc.U32() != Crc32(data, kHeaderSize + payload)) return DecodeStatus::kBadChecksum;
  }
  out->header.sequence = r.U32();
  out->header.time = r.F64();
  out->header.send_ns = r.U64();
  switch (out->header.type) {
    case MessageType::kHello:
      out->hello.dof = r.U32();
      out->hello.role = r.U32();
      if (out->hello.dof > kMaxJoints) return DecodeStatus::kBadCount;
      if (out->hello.role > 2) return DecodeStatus::kBadValue;
      break;
    case MessageType::kJointState: {
      JointState& s = out->joint_state;
      s.joint_count = r.U32();
      s.flags = r.U32();
      for (double& q : s.q) q = r.F64();
      if (s.joint_count > kMaxJoints) return DecodeStatus::kBadCount;
      if ((s.flags & ~JointState::kHolding) != 0 || !FiniteJoints(s.q, s.joint_count)) {
        return DecodeStatus::kBadValue;
      }
      break;
    }
    case MessageType::kJointTargets: {
      JointTargets& t = out->targets;
      t.joint_count = r.U32();
      t.reply_to = r.U32();
      t.status = r.I32();
      t.flags = r.U32();
      for (double& q : t.q_cmd) q = r.F64();
      r.Vec(&t.p_filtered), r.Vec(&t.h_filtered), r.Vec(&t.force), r.Vec(&t.torque);
      r.Raw(t.message.data(), t.message.size());
      t.estimate_status = r.I32();
      const std::uint32_t reserved = r.U32();
      r.Vec(&t.estimate_p), r.Vec(&t.estimate_h);
      if (t.joint_count > kMaxJoints) return DecodeStatus::kBadCount;
      if ((t.flags & ~kTargetFlagMask) != 0 || t.status < 0 || t.status > 255 ||
          t.estimate_status < JointTargets::kNoEstimate || t.estimate_status > 255 ||
          reserved != 0 || t.message.back() != '\0' || !FiniteJoints(t.q_cmd, t.joint_count)) {
        return DecodeStatus::kBadValue;
      }
      break;
    }
    case MessageType::kCapsulePose:
      r.Vec(&out->pose.p), r.Vec(&out->pose.h);
      break;
    case MessageType::kSensorFrame:
      r.Vec(&out->sensors.B_H[0]), r.Vec(&out->sensors.B_H[1]);
      out->sensors.saturated = r.U32();
      if (r.U32() != 0 || (out->sensors.saturated & ~3u) != 0) return DecodeStatus::kBadValue;
      r.Vec(&out->sensors.accel_I), r.Vec(&out->sensors.gyro_I);
      break;
    case MessageType::kBye:
      break;
  }
  // the size check above makes every read in range; a failed read would be a layout bug
  return r.ok() ? DecodeStatus::kOk : DecodeStatus::kBadSize;
}

}  // namespace capsim::hardware
