#pragma once
// Strict, typed reading of a scene's YAML tree (yaml-cpp), shared by the section parsers
// (scene/scene_sections.h). Every reader either returns a checked value or throws SceneError whose
// message names the file, the line and column of the offending node (yaml-cpp marks are 0-based;
// messages are 1-based), the key path (`tether.links`, `barriers[1].size`) and what was expected.
// Values that came from a `--set` override are blamed on the override instead of a file line.
//
// Unknown keys: a MapReader records every key a parser asks for (present or not); Finish() rejects
// any other key of the map, suggesting the nearest known one, so a typo is never silently ignored.
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "scene/scene.h"
#include "scene/scene_error.h"

namespace capsim::sim::scene_yaml {

// Where a scene's values come from: the file, and the --set overrides applied to its tree.
class SourceInfo {
 public:
  SourceInfo(std::string file, std::string dir);
  const std::string& file() const { return file_; }  // as given, for messages
  const std::string& dir() const { return dir_; }    // absolute folder, for relative paths
  // Records an applied override: its key path, its text (k=v) and the key paths it created.
  void AddOverride(std::string key_path, std::string text, std::vector<std::string> created);
  // "FILE:LINE:COL: " for a file node, "FILE: --set k=v: " for an overridden one.
  std::string Where(const YAML::Node& node, const std::string& key_path) const;
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key_path,
                         const std::string& what) const;

 private:
  struct Override {
    std::string key_path;
    std::string text;
    std::vector<std::string> created;  // ancestors that did not exist before the override
  };
  const Override* Responsible(const std::string& key_path) const;
  std::string file_;
  std::string dir_;
  std::vector<Override> overrides_;
};

// A closed or open interval for a real value; every number must also be finite.
struct Range {
  double lo = -HUGE_VAL;
  double hi = HUGE_VAL;
  bool lo_open = false;
  bool hi_open = false;
  static Range Any() { return {}; }
  static Range Positive() { return {0, HUGE_VAL, true, false}; }
  static Range NonNegative() { return {0, HUGE_VAL, false, false}; }
  static Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range LeftOpen(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
  bool Contains(double v) const;
  std::string Describe() const;  // "a finite number > 0", "a finite number in (0, 0.1]"
};

// A number for messages: up to 12 significant digits, no trailing zeros.
std::string FormatNumber(double v);
// Whether a rate (Hz) ticks every whole number of physics steps dt (to 1e-9 of its period): the
// loops that run at a rate (control, logging) count steps, so another rate would silently become
// 1 / (round(1 / (rate dt)) dt).
bool RateFitsStep(double rate, double dt);
// The error for a rate that does not: "expected a rate whose period is a whole number of physics
// steps (physics.dt = dt s), got rate Hz".
std::string RateStepMismatch(double rate, double dt);
// Short description of a node for "got ..." ("-1", "a list", "a map", "nothing").
std::string Describe(const YAML::Node& node);
// Joins a key path: Child("tether", "links") = "tether.links", Child("", "run") = "run".
std::string Child(const std::string& path, const std::string& key);
std::string Index(const std::string& path, std::size_t i);  // "barriers[2]"

// Typed readers of one value node (throw SceneError naming `path`).
double ReadDouble(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                  const Range& range);
long long ReadInt(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                  long long lo, long long hi);
std::uint64_t ReadUInt64(const SourceInfo& src, const YAML::Node& v, const std::string& path);
bool ReadBool(const SourceInfo& src, const YAML::Node& v, const std::string& path);
std::string ReadString(const SourceInfo& src, const YAML::Node& v, const std::string& path);
// A list of numbers; size < 0 accepts any non-empty length.
Eigen::VectorXd ReadVector(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                           int size, const Range& each);
// A file path, resolved against the scene's folder; must name an existing regular file.
std::string ReadExistingFile(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                             const std::string& what);

// What the readers saw of one scene key, for the reference of every key (scene/scene_keys.h,
// docs/scenes.md): its path with list indices as [] ("barriers[].size"), its type, the value the
// field held before it was read (the default) and the range it must lie in.
struct KeyRecord {
  std::string type;           // "number", "integer", "bool", "string", "[x, y, z]", "pose", "file", "map"
  std::string default_value;  // empty: none recorded
  std::string range;          // empty: any value of the type
};

// While a KeyRecorder exists on this thread, every MapReader records each key it asks for. One at
// a time; not for use while loading scenes concurrently on other threads (the record is
// thread-local).
class KeyRecorder {
 public:
  KeyRecorder();
  ~KeyRecorder();
  KeyRecorder(const KeyRecorder&) = delete;
  KeyRecorder& operator=(const KeyRecorder&) = delete;
  const std::map<std::string, KeyRecord>& keys() const { return keys_; }
  // Records `path` (indices already replaced); a later record with a type fills what an earlier
  // one without left out.
  static void Record(const std::string& path, const KeyRecord& record);

 private:
  std::map<std::string, KeyRecord> keys_;
};

// Reads one YAML map. An absent or null node reads as an empty map (all defaults).
class MapReader {
 public:
  MapReader(const SourceInfo& src, const YAML::Node& node, std::string path);
  const SourceInfo& src() const { return *src_; }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }
  std::string KeyPath(const std::string& key) const { return Child(path_, key); }

  // Registers `key` as known and returns its value node (an undefined node when absent).
  YAML::Node Get(const std::string& key);
  bool Has(const std::string& key) { return Get(key).IsDefined(); }
  // Like Get, but a missing key is an error saying what was expected.
  YAML::Node Require(const std::string& key, const std::string& expected);
  // Node to blame for `key`: its value when present, else this map (or the file start).
  YAML::Node At(const std::string& key) const;
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;

  // Each reads `key` into *out when present (leaving the default otherwise); true if present.
  bool Read(const std::string& key, double* out, const Range& range);
  bool Read(const std::string& key, int* out, long long lo, long long hi);
  bool Read(const std::string& key, std::uint64_t* out);
  bool Read(const std::string& key, bool* out);
  bool Read(const std::string& key, std::string* out);
  bool Read(const std::string& key, Eigen::Vector3d* out, const Range& each);
  bool Read(const std::string& key, PoseSpec* out);  // {position: [x, y, z], rpy: [r, p, y]}
  bool ReadFile(const std::string& key, std::string* out, const std::string& what);
  // A sub-map; absent reads as empty. The caller must call Finish() on it.
  MapReader Map(const std::string& key);

  // Rejects every key that no reader asked for, naming the nearest known key.
  void Finish() const;

 private:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
  };
  const SourceInfo* src_;
  YAML::Node node_;
  std::string path_;
  std::vector<Entry> entries_;
  std::vector<std::string> known_;
};

// Nearest of `candidates` to `word` by edit distance (case-insensitive), or "" if none is close
// (distance <= max(2, |word| / 3)).
std::string NearestKey(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace capsim::sim::scene_yaml
