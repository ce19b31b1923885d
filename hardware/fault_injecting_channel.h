#pragma once
// A DatagramChannel wrapper that damages what is sent through it, for tests of the link's
// robustness: loss, duplication, reordering (a datagram is held back and sent after the next
// one), corruption (random bytes flipped) and a silent peer (every send in a window of send
// indices is dropped). Seeded, so a test's faults are the same on every run.
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "hardware/datagram_channel.h"

namespace capsim::hardware {

struct FaultSpec {
  double drop = 0;       // probability a datagram is lost
  double duplicate = 0;  // probability it is sent twice
  double reorder = 0;    // probability it is held back and sent after the next one
  double corrupt = 0;    // probability 1-4 of its bytes are replaced by random ones
  long silent_from = -1;   // sends with index in [silent_from, silent_from + silent_count) vanish
  long silent_count = 0;
  std::uint64_t seed = 1;
};

struct FaultCounts {
  long sent = 0, dropped = 0, duplicated = 0, reordered = 0, corrupted = 0, silenced = 0;
};

class FaultInjectingChannel : public DatagramChannel {
 public:
  FaultInjectingChannel(std::unique_ptr<DatagramChannel> inner, const FaultSpec& spec)
      : inner_(std::move(inner)), spec_(spec), rng_(spec.seed) {}
  bool Send(const std::uint8_t* data, std::size_t size) override;
  bool FromPeer() const override { return inner_->FromPeer(); }
  bool AcceptSender() override { return inner_->AcceptSender(); }
  long Receive(std::uint8_t* data, std::size_t capacity, double timeout_s) override {
    return inner_->Receive(data, capacity, timeout_s);
  }
  const FaultCounts& counts() const { return counts_; }
  DatagramChannel* inner() { return inner_.get(); }

 private:
  bool Chance(double p);
  std::unique_ptr<DatagramChannel> inner_;
  FaultSpec spec_;
  std::mt19937_64 rng_;
  FaultCounts counts_;
  std::vector<std::uint8_t> held_;  // a datagram held back for reordering
  bool has_held_ = false;
  long index_ = 0;
};

}  // namespace capsim::hardware
