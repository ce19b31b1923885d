#pragma once
// The CapSim hardware protocol, version 2: the datagrams between capsim-control (the controller)
// and the arm and capsule electronics (or `capsim serve`, which plays both). Every datagram is one
// packet: a 32-byte header and a payload whose size is fixed by the message type, all fields
// little-endian, doubles as raw IEEE-754 binary64 bytes (so values cross the link bit for bit).
//
//   offset size field
//   0      4    magic 0x4D495343 ("CSIM" as bytes 43 53 49 4D)
//   4      2    version (kProtocolVersion)
//   6      2    message type (MessageType)
//   8      4    payload size in bytes (must equal PayloadSize(type))
//   12     4    sequence number, per sender and link, +1 per packet sent (Hello restarts it)
//   16     8    time: the sample / control-tick time the packet refers to, s (f64)
//   24     8    send time: the sender's monotonic clock, ns (u64; for latency only)
//   32     n    payload (n = PayloadSize(type))
//   32+n   4    CRC-32 (IEEE 802.3, as zlib's crc32) of bytes [0, 32 + n)
//
// The CRC is the protocol's own integrity check: UDP's checksum is optional (and off on some
// links), and a corrupted sequence number or time that decoded "fine" would wedge the receiver's
// sequence checks (every later packet looking old).
// The arm side is modelled on joint-target streaming as Mitsubishi's real-time external control
// (MXT) does it: the controller sends, the arm answers every command with its joint state, and
// one command per state is expected. Payload layouts: docs/hardware.md ("Protocol v2") and
// protocol.cc.
//
// Version 2 (from 1): joint-targets grew from 240 to 296 payload bytes, appending the estimator's
// status and pose (sensors mode), so that the arm side sees (and capsim serve logs) the estimate
// the controller stepped on; a v1 peer's packets are rejected as bad-version.
//
// Decode never reads outside [data, data + size) and rejects (with a reason) anything that is not
// exactly one well-formed packet: wrong magic, version, type, sizes, joint counts above
// kMaxJoints, non-finite joint angles, an unterminated message text.
#include <array>
#include <cstddef>
#include <cstdint>

namespace capsim::hardware {

constexpr std::uint32_t kMagic = 0x4D495343;
constexpr std::uint16_t kProtocolVersion = 2;
constexpr std::size_t kHeaderSize = 32;
constexpr std::size_t kTrailerSize = 4;  // CRC-32
constexpr int kMaxJoints = 8;
constexpr std::size_t kMessageTextSize = 64;  // JointTargets.message, NUL-terminated
constexpr std::size_t kMaxPacketSize = 512;   // larger than every packet

enum class MessageType : std::uint16_t {
  kHello = 1,         // controller -> arm / capsule: "send to me"; restarts sequence checks
  kJointState = 2,    // arm -> controller: measured joints
  kJointTargets = 3,  // controller -> arm: joint targets + controller diagnostics
  kCapsulePose = 4,   // capsule side -> controller: pose measurement (truth-noise mode)
  kSensorFrame = 5,   // capsule side -> controller: raw Hall triplets + IMU (sensors mode)
  kBye = 6,           // either way: the session ends
};
// Payload size of a type, 0 for an unknown type (kBye's payload is empty too: check IsKnownType).
std::size_t PayloadSize(MessageType type);
bool IsKnownType(std::uint16_t type);
const char* MessageTypeName(MessageType type);

struct Header {
  std::uint16_t version = kProtocolVersion;
  MessageType type = MessageType::kHello;
  std::uint32_t sequence = 0;
  double time = 0;            // s
  std::uint64_t send_ns = 0;  // sender's monotonic clock
};

using Vec3 = std::array<double, 3>;

struct Hello {
  std::uint32_t dof = 0;    // joints the controller drives (0: unknown)
  std::uint32_t role = 0;   // 1 robot link, 2 sensor link
};

struct JointState {
  static constexpr std::uint32_t kHolding = 1u;  // flags: the arm's watchdog holds position
  std::uint32_t joint_count = 0;  // <= kMaxJoints
  std::uint32_t flags = 0;
  std::array<double, kMaxJoints> q{};  // rad; the first joint_count are used (finite)
};

struct JointTargets {
  // flags
  static constexpr std::uint32_t kJointLimited = 1u << 0;
  static constexpr std::uint32_t kSpeedLimited = 1u << 1;   // the controller's own speed scaling
  static constexpr std::uint32_t kSingular = 1u << 2;
  static constexpr std::uint32_t kForceLimited = 1u << 3;
  static constexpr std::uint32_t kSafetySpeed = 1u << 4;    // the safety guard clamped a joint
  static constexpr std::uint32_t kSafetyForce = 1u << 5;    // the safety guard held the arm
  static constexpr std::uint32_t kStopped = 1u << 6;        // clean stop (sensor data lost)
  static constexpr std::uint32_t kNoStep = 1u << 7;         // no control step this state: repeat
  // with kNoStep: the step was due but its capsule sample had not come (a lock-step arm side
  // sends the sample and the state again rather than take the old targets)
  static constexpr std::uint32_t kSensorStale = 1u << 8;
  std::uint32_t joint_count = 0;  // <= kMaxJoints
  std::uint32_t reply_to = 0;     // sequence number of the JointState this answers
  std::int32_t status = 0;        // controller::ControlStatus code
  std::uint32_t flags = 0;
  std::array<double, kMaxJoints> q_cmd{};  // rad (finite)
  // diagnostics (what the simulator logs): filtered capsule pose, predicted wrench, W
  Vec3 p_filtered{}, h_filtered{}, force{}, torque{};
  std::array<char, kMessageTextSize> message{};  // status text, NUL-terminated
  // the capsule estimator's output of the step these targets come from (sensors mode):
  // controller::EstimatorStatus code (0 ok) or kNoEstimate (truth-noise mode: no estimator; or
  // no step yet, or stopped); the pose (W) is what the estimator gave, NaN when it rejected
  static constexpr std::int32_t kNoEstimate = -1;
  std::int32_t estimate_status = kNoEstimate;  // -1 .. 255
  Vec3 estimate_p{}, estimate_h{};             // capsule magnet centre, m; heading
};

struct CapsulePose {
  Vec3 p{};  // capsule magnet centre, m, W
  Vec3 h{};  // heading, W
};

struct SensorFrameMsg {
  std::array<Vec3, 2> B_H{};     // Hall triplets, T, own axes
  std::uint32_t saturated = 0;   // bit k: triplet k at its range limit
  Vec3 accel_I{}, gyro_I{};      // m/s^2, rad/s
};

// One packet: the header and the payload named by header.type (the other members are unused).
struct Packet {
  Header header;
  Hello hello;
  JointState joint_state;
  JointTargets targets;
  CapsulePose pose;
  SensorFrameMsg sensors;
};

enum class DecodeStatus : int {
  kOk = 0,
  kTooShort,     // shorter than a header
  kBadMagic,
  kBadVersion,
  kBadType,
  kBadSize,      // payload size field != the type's, or datagram size != header + payload + CRC
  kBadChecksum,  // CRC-32 mismatch
  kBadCount,     // joint count > kMaxJoints
  kBadValue,     // non-finite joint angle, unterminated text, unknown flag/role bits
  kCount,        // number of statuses
};
const char* DecodeStatusName(DecodeStatus status);

// CRC-32 (reflected polynomial 0xEDB88320, initial and final XOR 0xFFFFFFFF): zlib's crc32.
std::uint32_t Crc32(const std::uint8_t* data, std::size_t size);
// Size of a whole packet of this type (header + payload + CRC).
inline std::size_t PacketSize(MessageType type) { return kHeaderSize + PayloadSize(type) + kTrailerSize; }

// Writes the packet (header.type selects the payload) into buf; returns the size written, or 0 if
// capacity is too small or the packet would not decode (joint count > kMaxJoints).
std::size_t Encode(const Packet& packet, std::uint8_t* buf, std::size_t capacity);
// Parses exactly one packet from [data, data + size). On anything but kOk *out is unspecified.
DecodeStatus Decode(const std::uint8_t* data, std::size_t size, Packet* out);

}  // namespace capsim::hardware
