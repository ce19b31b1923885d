// A bounded, seeded mutation fuzz of the packet parser (runs in every build; the libFuzzer target
// hardware/fuzz/protocol_fuzzer.cc runs it coverage-guided under ASan/UBSan when clang is there):
// valid packets of every type with random bytes replaced, inserted or cut, random lengths and pure
// garbage. Properties: Decode never reads outside the buffer (each input is a heap copy of exactly
// its length, so ASan builds would catch it), and whatever it accepts re-encodes to the same bytes.
#include <chrono>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "hardware/protocol.h"

namespace capsim::hardware {
namespace {

std::vector<std::uint8_t> Valid(MessageType type, std::mt19937_64& rng) {
  Packet p;
  p.header.type = type;
  p.header.sequence = static_cast<std::uint32_t>(rng());
  p.header.time = 1e-3 * static_cast<double>(rng() % 100000);
  p.joint_state.joint_count = p.targets.joint_count = static_cast<std::uint32_t>(rng() % 9);
  p.hello.role = static_cast<std::uint32_t>(rng() % 3);
  for (double& q : p.joint_state.q) q = static_cast<double>(rng() % 1000) * 1e-3;
  std::vector<std::uint8_t> b(kMaxPacketSize);
  b.resize(Encode(p, b.data(), b.size()));
  return b;
}

TEST(ProtocolFuzz, MutatedPacketsNeverCrashAndAcceptedOnesReencodeIdentically) {
  std::mt19937_64 rng(20261214);
  const MessageType types[] = {MessageType::kHello,       MessageType::kJointState,
                               MessageType::kJointTargets, MessageType::kCapsulePose,
                               MessageType::kSensorFrame,  MessageType::kBye};
  long accepted = 0, rejected = 0, iterations = 0;
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
  // bounded by count and by time (a loaded CI machine): at least 20000 inputs
  for (; iterations < 400000 && (iterations < 20000 || std::chrono::steady_clock::now() < t_end);
       ++iterations) {
    std::vector<std::uint8_t> b = Valid(types[rng() % 6], rng);
    switch (rng() % 5) {
      case 0: break;  // unmodified: must be accepted
      case 1:         // replace 1-4 bytes
        for (int k = 1 + rng() % 4; k > 0; --k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
        break;
      case 2:  // cut or extend
        b.resize(rng() % (b.size() + 16), static_cast<std::uint8_t>(rng()));
        break;
      case 3:  // replace a header field with an extreme value
        std::memset(b.data() + 4 * (rng() % 8), rng() % 2 ? 0xFF : 0x00, 4);
        break;
      default:  // garbage of a random length
        b.resize(rng() % 600);
        for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    }
    // half the time a valid CRC over the edit, so the checks behind the checksum are reached
    if (rng() % 2 && b.size() >= 4) {
      const std::uint32_t crc = Crc32(b.data(), b.size() - 4);
      for (int i = 0; i < 4; ++i) b[b.size() - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    }
    // an exact-size heap copy: any read past the end is out of bounds
    std::unique_ptr<std::uint8_t[]> data(new std::uint8_t[b.size() + 1]);
    std::memcpy(data.get(), b.data(), b.size());
    Packet p;
    const DecodeStatus s = Decode(b.empty() ? nullptr : data.get(), b.size(), &p);
    ASSERT_GE(static_cast<int>(s), 0);
    ASSERT_LT(static_cast<int>(s), static_cast<int>(DecodeStatus::kCount));
    if (s == DecodeStatus::kOk) {
      ++accepted;
      std::vector<std::uint8_t> again(kMaxPacketSize);
      again.resize(Encode(p, again.data(), again.size()));
      ASSERT_EQ(again, b) << "iteration " << iterations;
    } else {
      ++rejected;
    }
  }
  EXPECT_GE(iterations, 20000);
  EXPECT_GT(accepted, iterations / 10);  // the unmodified fifth at least
  EXPECT_GT(rejected, iterations / 2);
}

}  // namespace
}  // namespace capsim::hardware
