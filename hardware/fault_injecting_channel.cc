// Fault injection for datagram links (see fault_injecting_channel.h).
#include "hardware/fault_injecting_channel.h"

namespace capsim::hardware {

bool FaultInjectingChannel::Chance(double p) {
  if (p <= 0) return false;
  // 53 random bits -> [0, 1): the same sequence on every platform (std::mt19937_64 is specified)
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53 < p;
}

bool FaultInjectingChannel::Send(const std::uint8_t* data, std::size_t size) {
  const long i = index_++;
  ++counts_.sent;
  if (spec_.silent_from >= 0 && i >= spec_.silent_from && i < spec_.silent_from + spec_.silent_count) {
    ++counts_.silenced;
    return true;  // the sender cannot tell: the datagram vanished on the way
  }
  if (Chance(spec_.drop)) {
    ++counts_.dropped;
    return true;
  }
  std::vector<std::uint8_t> bytes(data, data + size);
  if (Chance(spec_.corrupt) && !bytes.empty()) {
    ++counts_.corrupted;
    const int flips = 1 + static_cast<int>(rng_() % 4);
    for (int k = 0; k < flips; ++k) bytes[rng_() % bytes.size()] = static_cast<std::uint8_t>(rng_());
  }
  if (!has_held_ && Chance(spec_.reorder)) {
    ++counts_.reordered;
    held_ = bytes;
    has_held_ = true;
    return true;
  }
  bool ok = inner_->Send(bytes.data(), bytes.size());
  if (Chance(spec_.duplicate)) {
    ++counts_.duplicated;
    ok = inner_->Send(bytes.data(), bytes.size()) && ok;
  }
  if (has_held_) {  // the held-back datagram arrives after this one
    has_held_ = false;
    ok = inner_->Send(held_.data(), held_.size()) && ok;
  }
  return ok;
}

}  // namespace capsim::hardware
