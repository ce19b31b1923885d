// Field-map file format (see field_map_io.h): text header, then raw little-endian binary64 data.
// Numbers in the header are written with std::to_chars at 17 significant digits and read back
// with std::from_chars, both locale-independent, so the header round-trips every double exactly.
#include "magnetics/field_map_io.h"

#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>
#include <system_error>
#include <utility>
#include <vector>

namespace capsim::magnetics {
namespace {

constexpr const char* kUnitsLine = "position=m B=T dB=T/m d2B=T/m^2";
constexpr const char* kLayoutLine =
    "B_rho dB_rho/drho dB_rho/dz d2B_rho/drhodz B_z dB_z/drho dB_z/dz d2B_z/drhodz";
constexpr const char* kOrderLine = "rho-fastest";
constexpr std::size_t kMaxHeaderBytes = 1 << 16;
constexpr std::size_t kMaxLineBytes = 4096;

std::string FormatDouble(double value) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), value, std::chars_format::general, 17);
  return std::string(buf, result.ptr);
}

bool ParseDouble(const std::string& text, double* value) {
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

bool ParseInt64(const std::string& text, std::int64_t* value) {
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

std::uint64_t Fnv1a64(const unsigned char* bytes, std::size_t n) {
  std::uint64_t hash = 14695981039346656037ull;
  for (std::size_t k = 0; k < n; ++k) {
    hash ^= bytes[k];
    hash *= 1099511628211ull;
  }
  return hash;
}

std::string Hex64(std::uint64_t value) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016" PRIx64, value);
  return buf;
}

// The file stores little-endian bytes; on a big-endian host each double is byte-swapped.
constexpr bool kHostIsLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

void SwapBytesIfBigEndian(unsigned char* bytes, std::size_t n_doubles) {
  if (kHostIsLittleEndian) return;
  for (std::size_t k = 0; k < n_doubles; ++k) {
    unsigned char* d = bytes + 8 * k;
    for (int b = 0; b < 4; ++b) std::swap(d[b], d[7 - b]);
  }
}

FieldMapIoResult Fail(FieldMapIoStatus status, const std::string& path, const std::string& what) {
  return {status, path + ": " + what};
}

struct FileCloser {
  std::FILE* f;
  ~FileCloser() {
    if (f != nullptr) std::fclose(f);
  }
};

// Reads one '\n'-terminated line (without the '\n'). False at end of file or on an over-long line.
bool ReadLine(std::FILE* f, std::string* line, bool* too_long) {
  line->clear();
  *too_long = false;
  for (;;) {
    const int c = std::fgetc(f);
    if (c == EOF) return false;
    if (c == '\n') return true;
    if (line->size() >= kMaxLineBytes) {
      *too_long = true;
      return false;
    }
    line->push_back(static_cast<char>(c));
  }
}

}  // namespace

const char* FieldMapIoStatusName(FieldMapIoStatus status) {
  switch (status) {
    case FieldMapIoStatus::kOk:
      return "ok";
    case FieldMapIoStatus::kCannotOpen:
      return "cannot open";
    case FieldMapIoStatus::kBadHeader:
      return "bad header";
    case FieldMapIoStatus::kWrongVersion:
      return "wrong version";
    case FieldMapIoStatus::kTruncated:
      return "truncated";
    case FieldMapIoStatus::kCorrupt:
      return "corrupt";
    case FieldMapIoStatus::kNonFiniteData:
      return "non-finite data";
    case FieldMapIoStatus::kWriteFailed:
      return "write failed";
  }
  return "unknown";
}

std::string FormatFieldMapHeader(const FieldMap& map) {
  const std::size_t n_bytes = map.data().size() * sizeof(double);
  std::vector<unsigned char> bytes(n_bytes);
  if (n_bytes > 0) std::memcpy(bytes.data(), map.data().data(), n_bytes);
  SwapBytesIfBigEndian(bytes.data(), map.data().size());
  std::string h;
  h += std::string(kFieldMapFormatName) + " " + std::to_string(kFieldMapFormatVersion) + "\n";
  h += "# Axisymmetric field map of an axially magnetized cylinder, one (rho, z) quadrant; "
       "see magnetics/field_map_io.h\n";
  h += "magnet.radius " + FormatDouble(map.magnet().radius) + "\n";
  h += "magnet.length " + FormatDouble(map.magnet().length) + "\n";
  h += "magnet.remanence " + FormatDouble(map.magnet().remanence) + "\n";
  h += "grid.step " + FormatDouble(map.step()) + "\n";
  h += "grid.n_rho " + std::to_string(map.n_rho()) + "\n";
  h += "grid.n_z " + std::to_string(map.n_z()) + "\n";
  h += std::string("units ") + kUnitsLine + "\n";
  h += std::string("node_layout ") + kLayoutLine + "\n";
  h += std::string("node_order ") + kOrderLine + "\n";
  h += "data float64-le " + std::to_string(n_bytes) + "\n";
  h += "checksum fnv1a64 " + Hex64(Fnv1a64(bytes.data(), n_bytes)) + "\n";
  h += "end_header\n";
  return h;
}

FieldMapIoResult SaveFieldMap(const FieldMap& map, const std::string& path) {
  if (map.empty())
    return Fail(FieldMapIoStatus::kWriteFailed, path, "refusing to save an empty map");
  const std::string tmp = path + ".tmp";
  std::string header;
  std::vector<unsigned char> bytes;
  try {
    header = FormatFieldMapHeader(map);
    bytes.resize(map.data().size() * sizeof(double));
  } catch (const std::bad_alloc&) {
    return Fail(FieldMapIoStatus::kWriteFailed, path, "out of memory");
  }
  std::memcpy(bytes.data(), map.data().data(), bytes.size());
  SwapBytesIfBigEndian(bytes.data(), map.data().size());

  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    return Fail(FieldMapIoStatus::kWriteFailed, path,
                "cannot create " + tmp + ": " + std::strerror(errno));
  }
  bool ok = std::fwrite(header.data(), 1, header.size(), f) == header.size();
  ok = ok && std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  ok = ok && std::fflush(f) == 0;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    return Fail(FieldMapIoStatus::kWriteFailed, path, "cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    return Fail(FieldMapIoStatus::kWriteFailed, path, "cannot rename " + tmp + ": " + reason);
  }
  return {};
}

FieldMapIoResult LoadFieldMap(const std::string& path, FieldMap* map) {
  *map = FieldMap();
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    return Fail(FieldMapIoStatus::kCannotOpen, path,
                std::string("cannot open: ") + std::strerror(errno));
  }
  FileCloser closer{f};
  try {
    std::string line;
    bool too_long = false;
    if (!ReadLine(f, &line, &too_long)) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "not a field-map file: expected a first line \"" +
                      std::string(kFieldMapFormatName) + " <version>\"");
    }
    const std::string magic = std::string(kFieldMapFormatName) + " ";
    if (line.compare(0, magic.size(), magic) != 0) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "not a field-map file: expected a first line \"" +
                      std::string(kFieldMapFormatName) + " <version>\"");
    }
    std::int64_t version = 0;
    if (!ParseInt64(line.substr(magic.size()), &version)) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "format version: expected an integer, got \"" + line.substr(magic.size()) + "\"");
    }
    if (version != kFieldMapFormatVersion) {
      return Fail(FieldMapIoStatus::kWrongVersion, path,
                  "format version " + std::to_string(version) + ": expected " +
                      std::to_string(kFieldMapFormatVersion));
    }

    // key -> value, each exactly once
    const char* const kKeys[] = {
        "magnet.radius", "magnet.length", "magnet.remanence", "grid.step", "grid.n_rho", "grid.n_z",
        "units",         "node_layout",   "node_order",       "data",      "checksum"};
    constexpr int kNumKeys = sizeof(kKeys) / sizeof(kKeys[0]);
    std::string values[kNumKeys];
    bool seen[kNumKeys] = {};
    std::size_t header_bytes = line.size() + 1;
    bool ended = false;
    int line_no = 1;
    while (ReadLine(f, &line, &too_long)) {
      ++line_no;
      header_bytes += line.size() + 1;
      if (header_bytes > kMaxHeaderBytes) {
        return Fail(FieldMapIoStatus::kBadHeader, path, "header longer than 64 KiB");
      }
      if (line == "end_header") {
        ended = true;
        break;
      }
      if (!line.empty() && line[0] == '#') continue;
      const std::size_t space = line.find(' ');
      const std::string key = line.substr(0, space);
      const std::string value = space == std::string::npos ? "" : line.substr(space + 1);
      int k = 0;
      while (k < kNumKeys && key != kKeys[k]) ++k;
      if (k == kNumKeys) {
        return Fail(FieldMapIoStatus::kBadHeader, path,
                    "header line " + std::to_string(line_no) + ": unknown key \"" + key + "\"");
      }
      if (seen[k]) {
        return Fail(FieldMapIoStatus::kBadHeader, path, "header: duplicate key \"" + key + "\"");
      }
      seen[k] = true;
      values[k] = value;
    }
    if (too_long) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "header line " + std::to_string(line_no + 1) + " longer than 4096 bytes");
    }
    if (!ended) {
      return Fail(FieldMapIoStatus::kTruncated, path, "header ends before \"end_header\"");
    }
    for (int k = 0; k < kNumKeys; ++k) {
      if (!seen[k]) {
        return Fail(FieldMapIoStatus::kBadHeader, path,
                    std::string("header: missing key \"") + kKeys[k] + "\"");
      }
    }

    CylinderMagnet magnet{};
    double step = 0;
    std::int64_t n_rho = 0, n_z = 0;
    auto number = [&](int k, double* out) {
      return ParseDouble(values[k], out) && std::isfinite(*out);
    };
    if (!number(0, &magnet.radius) || !(magnet.radius > 0)) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "magnet.radius: expected a finite number > 0 (m), got \"" + values[0] + "\"");
    }
    if (!number(1, &magnet.length) || !(magnet.length > 0)) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "magnet.length: expected a finite number > 0 (m), got \"" + values[1] + "\"");
    }
    if (!number(2, &magnet.remanence) || magnet.remanence == 0) {
      return Fail(
          FieldMapIoStatus::kBadHeader, path,
          "magnet.remanence: expected a finite non-zero number (T), got \"" + values[2] + "\"");
    }
    if (!number(3, &step) || !(step > 0)) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "grid.step: expected a finite number > 0 (m), got \"" + values[3] + "\"");
    }
    if (!ParseInt64(values[4], &n_rho) || n_rho < 2 || n_rho > kFieldMapMaxNodes) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "grid.n_rho: expected an integer >= 2, got \"" + values[4] + "\"");
    }
    if (!ParseInt64(values[5], &n_z) || n_z < 2 || n_z > kFieldMapMaxNodes) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "grid.n_z: expected an integer >= 2, got \"" + values[5] + "\"");
    }
    if (n_rho * n_z > kFieldMapMaxNodes) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "grid: " + std::to_string(n_rho) + " x " + std::to_string(n_z) +
                      " nodes exceed the limit of " + std::to_string(kFieldMapMaxNodes));
    }
    if (values[6] != kUnitsLine) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  std::string("units: expected \"") + kUnitsLine + "\", got \"" + values[6] + "\"");
    }
    if (values[7] != kLayoutLine) {
      return Fail(
          FieldMapIoStatus::kBadHeader, path,
          std::string("node_layout: expected \"") + kLayoutLine + "\", got \"" + values[7] + "\"");
    }
    if (values[8] != kOrderLine) {
      return Fail(
          FieldMapIoStatus::kBadHeader, path,
          std::string("node_order: expected \"") + kOrderLine + "\", got \"" + values[8] + "\"");
    }
    const std::size_t n_values =
        static_cast<std::size_t>(n_rho) * static_cast<std::size_t>(n_z) * kFieldMapNodeStride;
    const std::size_t n_bytes = n_values * sizeof(double);
    const std::string data_prefix = "float64-le ";
    std::int64_t declared = -1;
    if (values[9].compare(0, data_prefix.size(), data_prefix) != 0 ||
        !ParseInt64(values[9].substr(data_prefix.size()), &declared) ||
        declared != static_cast<std::int64_t>(n_bytes)) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "data: expected \"float64-le " + std::to_string(n_bytes) +
                      "\" for the declared grid, got \"" + values[9] + "\"");
    }
    const std::string checksum_prefix = "fnv1a64 ";
    if (values[10].compare(0, checksum_prefix.size(), checksum_prefix) != 0 ||
        values[10].size() != checksum_prefix.size() + 16) {
      return Fail(FieldMapIoStatus::kBadHeader, path,
                  "checksum: expected \"fnv1a64 <16 hex digits>\", got \"" + values[10] + "\"");
    }

    std::vector<double> data(n_values);
    unsigned char* bytes = reinterpret_cast<unsigned char*>(data.data());
    const std::size_t got = std::fread(bytes, 1, n_bytes, f);
    if (got != n_bytes) {
      return Fail(FieldMapIoStatus::kTruncated, path,
                  "truncated: header declares " + std::to_string(n_bytes) +
                      " data bytes, file holds " + std::to_string(got));
    }
    if (std::fgetc(f) != EOF) {
      return Fail(FieldMapIoStatus::kCorrupt, path,
                  "trailing bytes after the " + std::to_string(n_bytes) + " declared data bytes");
    }
    const std::string checksum = Hex64(Fnv1a64(bytes, n_bytes));
    if (values[10].substr(checksum_prefix.size()) != checksum) {
      return Fail(FieldMapIoStatus::kCorrupt, path,
                  "checksum mismatch: header says " + values[10].substr(checksum_prefix.size()) +
                      ", data hashes to " + checksum);
    }
    SwapBytesIfBigEndian(bytes, n_values);
    std::string error;
    if (!map->Assign(magnet, step, static_cast<int>(n_rho), static_cast<int>(n_z), std::move(data),
                     &error)) {
      const bool non_finite = error.find("non-finite") != std::string::npos;
      return Fail(non_finite ? FieldMapIoStatus::kNonFiniteData : FieldMapIoStatus::kBadHeader,
                  path, error);
    }
    return {};
  } catch (const std::bad_alloc&) {
    *map = FieldMap();
    return Fail(FieldMapIoStatus::kBadHeader, path, "out of memory for the declared grid");
  }
}

}  // namespace capsim::magnetics
