// FaultInjectingChannel: the faults it promises happen at about their rates, deterministically
// for a seed, and the silent window silences exactly its sends.
#include "hardware/fault_injecting_channel.h"

#include <vector>

#include <gtest/gtest.h>

#include "memory_channel.h"

namespace capsim::hardware {
namespace {

std::vector<int> SendThrough(const FaultSpec& spec, int n, FaultCounts* counts) {
  auto pair = testing::MakeChannelPair();
  FaultInjectingChannel faulty(std::move(pair.a), spec);
  for (int i = 0; i < n; ++i) {
    const std::uint8_t b[4] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8), 0, 0};
    faulty.Send(b, 4);
  }
  *counts = faulty.counts();
  std::vector<int> got;
  std::uint8_t buf[8];
  while (pair.b->Receive(buf, sizeof buf, 0) == 4) got.push_back(buf[0] | buf[1] << 8);
  return got;
}

TEST(FaultInjection, RatesAreAsSpecifiedAndSeeded) {
  FaultSpec spec;
  spec.drop = 0.1, spec.duplicate = 0.05, spec.reorder = 0.05, spec.seed = 42;
  FaultCounts c;
  const int n = 10000;
  const std::vector<int> got = SendThrough(spec, n, &c);
  // binomial counts: 5 sigma bands (sigma = sqrt(n p (1-p)) = 30 for p = 0.1, 22 for 0.05)
  EXPECT_NEAR(c.dropped, 1000, 150);
  EXPECT_NEAR(c.duplicated, 0.9 * 500, 110);
  EXPECT_NEAR(c.reordered, 0.9 * 500, 110);
  // everything not dropped arrives, duplicates twice; a datagram held back by the last send
  // may still be waiting for its successor
  const long expected = n - c.dropped + c.duplicated;
  EXPECT_LE(static_cast<long>(got.size()), expected);
  EXPECT_GE(static_cast<long>(got.size()), expected - 1);
  int out_of_order = 0;
  for (std::size_t i = 1; i < got.size(); ++i) out_of_order += got[i] < got[i - 1];
  EXPECT_GE(out_of_order, c.reordered - 1);  // each reordering shows up (the last may be held)
  FaultCounts c2;
  EXPECT_EQ(SendThrough(spec, n, &c2), got);  // same seed, same faults
  spec.seed = 43;
  EXPECT_NE(SendThrough(spec, n, &c2), got);
}

TEST(FaultInjection, SilentWindowDropsExactlyItsSends) {
  FaultSpec spec;
  spec.silent_from = 10, spec.silent_count = 5;
  FaultCounts c;
  const std::vector<int> got = SendThrough(spec, 30, &c);
  EXPECT_EQ(c.silenced, 5);
  ASSERT_EQ(got.size(), 25u);
  EXPECT_EQ(got[9], 9);
  EXPECT_EQ(got[10], 15);
}

TEST(FaultInjection, CorruptionChangesBytes) {
  FaultSpec spec;
  spec.corrupt = 1.0;
  FaultCounts c;
  auto pair = testing::MakeChannelPair();
  FaultInjectingChannel faulty(std::move(pair.a), spec);
  int changed = 0;
  for (int i = 0; i < 100; ++i) {
    std::uint8_t b[64] = {};
    faulty.Send(b, sizeof b);
    std::uint8_t r[64];
    ASSERT_EQ(pair.b->Receive(r, sizeof r, 0), 64);
    bool diff = false;
    for (int k = 0; k < 64; ++k) diff |= r[k] != 0;
    changed += diff;
  }
  EXPECT_EQ(faulty.counts().corrupted, 100);
  EXPECT_GE(changed, 95);  // a random replacement byte is 0 with probability 1/256 per flip
}

}  // namespace
}  // namespace capsim::hardware
