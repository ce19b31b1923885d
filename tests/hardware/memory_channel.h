#pragma once
// Test helper: a pair of in-memory DatagramChannels (what one end sends, the other receives), thread
// safe, so the protocol layers above can be tested without sockets and with exact control over
// what arrives.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

#include "hardware/datagram_channel.h"

namespace capsim::hardware::testing {

class DatagramQueue {
 public:
  void Push(std::vector<std::uint8_t> d) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      q_.push_back(std::move(d));
    }
    cv_.notify_all();
  }
  long Pop(std::uint8_t* data, std::size_t capacity, double timeout_s) {
    std::unique_lock<std::mutex> lock(mu_);
    if (timeout_s > 0) {
      cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return !q_.empty(); });
    }
    if (q_.empty()) return -1;
    std::vector<std::uint8_t> d = std::move(q_.front());
    q_.pop_front();
    for (std::size_t i = 0; i < d.size() && i < capacity; ++i) data[i] = d[i];
    return static_cast<long>(d.size());
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::vector<std::uint8_t>> q_;
};

class MemoryChannel : public DatagramChannel {
 public:
  MemoryChannel(std::shared_ptr<DatagramQueue> out, std::shared_ptr<DatagramQueue> in)
      : out_(std::move(out)), in_(std::move(in)) {}
  bool Send(const std::uint8_t* data, std::size_t size) override {
    out_->Push(std::vector<std::uint8_t>(data, data + size));
    return true;
  }
  long Receive(std::uint8_t* data, std::size_t capacity, double timeout_s) override {
    return in_->Pop(data, capacity, timeout_s);
  }

 private:
  std::shared_ptr<DatagramQueue> out_, in_;
};

struct ChannelPair {
  std::unique_ptr<MemoryChannel> a, b;
};
inline ChannelPair MakeChannelPair() {
  auto ab = std::make_shared<DatagramQueue>(), ba = std::make_shared<DatagramQueue>();
  return {std::make_unique<MemoryChannel>(ab, ba), std::make_unique<MemoryChannel>(ba, ab)};
}

}  // namespace capsim::hardware::testing
