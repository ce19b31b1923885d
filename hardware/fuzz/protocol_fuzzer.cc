// libFuzzer target for the packet parser (built with clang -fsanitize=fuzzer,address,undefined by
// hardware/CMakeLists.txt when clang is available; CTest runs it for a few seconds). Two uses of
// each input: as a raw datagram, and as a set of byte edits on a valid packet of the type its
// first byte selects (so the fuzzer reaches deep into each payload without a seed corpus).
// Properties: no out-of-bounds read (ASan), no undefined behaviour (UBSan), and whatever Decode
// accepts re-encodes to exactly the same bytes.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "hardware/protocol.h"

using namespace capsim::hardware;

namespace {

void Check(const std::uint8_t* data, std::size_t size) {
  // an exact-size heap copy, so ASan sees any read past its end
  std::vector<std::uint8_t> copy(data, data + size);
  Packet p;
  if (Decode(copy.empty() ? nullptr : copy.data(), copy.size(), &p) != DecodeStatus::kOk) return;
  std::uint8_t again[kMaxPacketSize];
  const std::size_t n = Encode(p, again, sizeof again);
  if (n != size || std::memcmp(again, copy.data(), size) != 0) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Check(data, size);
  if (size < 1) return 0;
  Packet base;
  base.header.type = static_cast<MessageType>(1 + data[0] % 6);
  base.joint_state.joint_count = base.targets.joint_count = 6;
  std::uint8_t buf[kMaxPacketSize];
  std::size_t n = Encode(base, buf, sizeof buf);
  if (n == 0) std::abort();  // a default packet of every type must encode
  // edits: (offset, value) byte pairs; a final odd byte sets the length
  for (std::size_t i = 1; i + 1 < size; i += 2) buf[data[i] % n] = data[i + 1];
  if (size % 2 == 0) n = data[size - 1] % (n + 1);
  Check(buf, n);
  // and once more with a valid CRC over the edits, to reach the checks behind the checksum
  if (n >= kTrailerSize) {
    const std::uint32_t crc = Crc32(buf, n - kTrailerSize);
    for (std::size_t i = 0; i < kTrailerSize; ++i) buf[n - kTrailerSize + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    Check(buf, n);
  }
  return 0;
}
