#pragma once
// Field-map files: a self-describing text header followed by the node data as raw IEEE-754
// binary64, little-endian, so a save/load round trip is bit-exact and the header can be read with
// `head`.
//
//   capsim-field-map 1
//   # <free comment lines start with '#'>
//   magnet.radius 0.050799999999999998           (m, 17 significant digits)
//   magnet.length 0.1016                         (m)
//   magnet.remanence 1.48                        (T)
//   grid.step 0.001                              (m, the same along rho and z; node k at k*step)
//   grid.n_rho 301                               (nodes along rho, rho from 0)
//   grid.n_z 301                                 (nodes along z, z from 0)
//   units position=m B=T dB=T/m d2B=T/m^2
//   node_layout B_rho dB_rho/drho dB_rho/dz d2B_rho/drhodz B_z dB_z/drho dB_z/dz d2B_z/drhodz
//   node_order rho-fastest
//   data float64-le <bytes>                      (= n_rho * n_z * 8 values * 8 bytes)
//   checksum fnv1a64 <16 hex digits>             (FNV-1a over the data bytes)
//   end_header
//   <data bytes, nothing after them>
//
// Every key is required exactly once, in any order; an unknown key, a units/layout/order line other
// than the ones above, or a version other than kFieldMapFormatVersion is rejected. Nodes that only
// excluded cells use (on the side-wall current sheet, see field_map.h) may hold NaN; any other
// non-finite value is rejected. Nothing here throws.
#include <string>

#include "magnetics/field_map.h"

namespace capsim::magnetics {

inline constexpr int kFieldMapFormatVersion = 1;
inline constexpr const char* kFieldMapFormatName = "capsim-field-map";

enum class FieldMapIoStatus {
  kOk,
  kCannotOpen,     // the file cannot be opened (missing, unreadable, or the directory is absent)
  kBadHeader,      // not a field-map file, a malformed/missing/unknown key, or invalid values
  kWrongVersion,   // a field-map file of another format version
  kTruncated,      // fewer data bytes than the header declares
  kCorrupt,        // trailing bytes after the data, or a checksum mismatch
  kNonFiniteData,  // NaN or infinity in a node that a valid cell uses
  kWriteFailed,    // saving: the temporary file could not be written or renamed
};
const char* FieldMapIoStatusName(FieldMapIoStatus status);

struct FieldMapIoResult {
  FieldMapIoStatus status = FieldMapIoStatus::kOk;
  std::string message;  // one line naming the file and what was wrong; empty on kOk
  bool ok() const { return status == FieldMapIoStatus::kOk; }
};

// Writes `map` to `path` atomically: to `path`.tmp first, then renamed over `path`. On failure the
// temporary file is removed and `path` is left as it was.
FieldMapIoResult SaveFieldMap(const FieldMap& map, const std::string& path);

// Reads a map written by SaveFieldMap. On failure *map is left empty.
FieldMapIoResult LoadFieldMap(const std::string& path, FieldMap* map);

// The header text SaveFieldMap writes (up to and including "end_header\n"), for tests and tools.
std::string FormatFieldMapHeader(const FieldMap& map);

}  // namespace capsim::magnetics
