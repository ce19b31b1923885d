// Strict typed YAML readers for scenes (see scene_yaml.h).
#include "scene/scene_yaml.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cctype>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace capsim::sim::scene_yaml {
namespace {

bool StartsWithPath(const std::string& path, const std::string& prefix) {
  // true when `path` is `prefix` or lies under it ("a.b" under "a"; "a[1]" under "a").
  if (path.size() < prefix.size() || path.compare(0, prefix.size(), prefix) != 0) return false;
  if (path.size() == prefix.size()) return true;
  const char next = path[prefix.size()];
  return next == '.' || next == '[';
}

// yaml-cpp gives quoted scalars the tag "!" and plain ones "?": a quoted "1.5" is a string.
bool IsPlainScalar(const YAML::Node& v) { return v.IsScalar() && v.Tag() != "!"; }

}  // namespace

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

bool RateFitsStep(double rate, double dt) {
  const double steps = 1 / (rate * dt);
  const double whole = std::round(steps);
  return whole >= 1 && std::abs(steps - whole) <= 1e-9 * steps;
}

std::string RateStepMismatch(double rate, double dt) {
  return "expected a rate whose period is a whole number of physics steps (physics.dt = " + FormatNumber(dt) +
         " s), got " + FormatNumber(rate) + " Hz";
}

SourceInfo::SourceInfo(std::string file, std::string dir)
    : file_(std::move(file)), dir_(std::move(dir)) {}

void SourceInfo::AddOverride(std::string key_path, std::string text,
                             std::vector<std::string> created) {
  overrides_.push_back({std::move(key_path), std::move(text), std::move(created)});
}

const SourceInfo::Override* SourceInfo::Responsible(const std::string& key_path) const {
  // the last override wins, as it does when applied to the tree
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    if (StartsWithPath(key_path, it->key_path)) return &*it;
    for (const std::string& created : it->created) {
      if (created == key_path) return &*it;
    }
  }
  return nullptr;
}

std::string SourceInfo::Where(const YAML::Node& node, const std::string& key_path) const {
  if (const Override* o = Responsible(key_path)) return file_ + ": --set " + o->text + ": ";
  if (node.IsDefined()) {
    const YAML::Mark mark = node.Mark();
    if (mark.line >= 0) {
      return file_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
             ": ";
    }
  }
  return file_ + ": ";
}

void SourceInfo::Fail(const YAML::Node& node, const std::string& key_path,
                      const std::string& what) const {
  throw SceneError(Where(node, key_path) + (key_path.empty() ? "" : key_path + ": ") + what);
}

bool Range::Contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::Describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return "a finite number in " + std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " +
           FormatNumber(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) return "a finite number " + std::string(lo_open ? "> " : ">= ") + FormatNumber(lo);
  if (has_hi) return "a finite number " + std::string(hi_open ? "< " : "<= ") + FormatNumber(hi);
  return "a finite number";
}

std::string Describe(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? "the string \"" + node.Scalar() + "\"" : "'" + node.Scalar() + "'";
    default: return "an undefined value";
  }
}

std::string Child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

namespace {

thread_local KeyRecorder* active_recorder = nullptr;

// "barriers[2].size" -> "barriers[].size"
std::string WithoutIndices(const std::string& path) {
  std::string out;
  bool in_index = false;
  for (char c : path) {
    if (c == '[') {
      in_index = true;
      out += "[]";
    } else if (c == ']') {
      in_index = false;
    } else if (!in_index) {
      out += c;
    }
  }
  return out;
}

void Note(const std::string& path, const std::string& type, const std::string& default_value,
          const std::string& range) {
  if (active_recorder) KeyRecorder::Record(WithoutIndices(path), {type, default_value, range});
}

std::string IntRange(long long lo, long long hi) {
  const bool has_lo = lo > INT_MIN, has_hi = hi < INT_MAX;
  if (has_lo && has_hi) return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (has_lo) return ">= " + std::to_string(lo);
  if (has_hi) return "<= " + std::to_string(hi);
  return "";
}

std::string RangeText(const Range& r) {
  const std::string d = r.Describe();
  const std::string prefix = "a finite number";
  return d.size() > prefix.size() ? d.substr(prefix.size() + 1) : "";
}

std::string VectorText(const Eigen::Vector3d& v) {
  return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + "]";
}

}  // namespace

// ReadDouble without recording the key (a list's elements belong to the list's key).
double DoubleAt(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                const Range& range) {
  double value = 0;
  if (!IsPlainScalar(v) || !YAML::convert<double>::decode(v, value)) {
    src.Fail(v, path, "expected " + range.Describe() + ", got " + Describe(v));
  }
  if (!range.Contains(value)) {
    src.Fail(v, path, "expected " + range.Describe() + ", got " + v.Scalar());
  }
  return value;
}

double ReadDouble(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                  const Range& range) {
  Note(path, "number", "", RangeText(range));
  return DoubleAt(src, v, path, range);
}

long long ReadInt(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                  long long lo, long long hi) {
  Note(path, "integer", "", IntRange(lo, hi));
  std::string expected = "an integer";
  if (lo > LLONG_MIN && hi < LLONG_MAX) {
    expected += " in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  } else if (lo > LLONG_MIN) {
    expected += " >= " + std::to_string(lo);
  } else if (hi < LLONG_MAX) {
    expected += " <= " + std::to_string(hi);
  }
  long long value = 0;
  if (!IsPlainScalar(v) || !YAML::convert<long long>::decode(v, value)) {
    src.Fail(v, path, "expected " + expected + ", got " + Describe(v));
  }
  if (value < lo || value > hi) src.Fail(v, path, "expected " + expected + ", got " + v.Scalar());
  return value;
}

std::uint64_t ReadUInt64(const SourceInfo& src, const YAML::Node& v, const std::string& path) {
  // decimal digits only: yaml-cpp would wrap "-1" around for unsigned types
  const std::string expected = "an integer in [0, 18446744073709551615]";
  if (!IsPlainScalar(v)) src.Fail(v, path, "expected " + expected + ", got " + Describe(v));
  const std::string& s = v.Scalar();
  const bool digits = !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isdigit(c) != 0;
  });
  std::uint64_t value = 0;
  bool overflow = false;
  for (char c : s) {
    const std::uint64_t d = static_cast<std::uint64_t>(c - '0');
    if (value > (UINT64_MAX - d) / 10) overflow = true;
    value = value * 10 + d;
  }
  if (!digits || overflow) src.Fail(v, path, "expected " + expected + ", got " + Describe(v));
  return value;
}

bool ReadBool(const SourceInfo& src, const YAML::Node& v, const std::string& path) {
  Note(path, "bool", "", "");
  bool value = false;
  if (!IsPlainScalar(v) || !YAML::convert<bool>::decode(v, value)) {
    src.Fail(v, path, "expected true or false, got " + Describe(v));
  }
  return value;
}

std::string ReadString(const SourceInfo& src, const YAML::Node& v, const std::string& path) {
  Note(path, "string", "", "");
  if (!v.IsScalar()) src.Fail(v, path, "expected a string, got " + Describe(v));
  return v.Scalar();
}

Eigen::VectorXd ReadVector(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                           int size, const Range& each) {
  const std::string expected =
      size >= 0 ? "a list of " + std::to_string(size) + " numbers" : "a non-empty list of numbers";
  Note(path, size >= 0 ? "list of " + std::to_string(size) + " numbers" : "list of numbers", "",
       RangeText(each).empty() ? "" : "each " + RangeText(each));
  if (!v.IsSequence()) src.Fail(v, path, "expected " + expected + ", got " + Describe(v));
  if ((size >= 0 && static_cast<int>(v.size()) != size) || (size < 0 && v.size() == 0)) {
    src.Fail(v, path, "expected " + expected + ", got " + std::to_string(v.size()));
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    out[static_cast<Eigen::Index>(i)] = DoubleAt(src, v[i], Index(path, i), each);
  }
  return out;
}

std::string ReadExistingFile(const SourceInfo& src, const YAML::Node& v, const std::string& path,
                             const std::string& what) {
  Note(path, "file", "", "an existing file (relative to the scene's folder)");
  const std::string text = ReadString(src, v, path);
  if (text.empty()) src.Fail(v, path, "expected the path of " + what + ", got an empty string");
  namespace fs = std::filesystem;
  fs::path p(text);
  if (p.is_relative()) p = fs::path(src.dir()) / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    src.Fail(v, path, what + " not found: " + p.string() + " (relative paths start at the scene's folder)");
  }
  return p.string();
}

MapReader::MapReader(const SourceInfo& src, const YAML::Node& node, std::string path)
    : src_(&src), node_(node), path_(std::move(path)) {
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsMap()) src.Fail(node, path_, "expected a map of keys, got " + Describe(node));
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) {
      src.Fail(it->first, path_, "expected plain keys, got " + Describe(it->first) + " as a key");
    }
    const std::string key = it->first.Scalar();
    for (const Entry& e : entries_) {
      if (e.key == key) {
        src.Fail(it->first, Child(path_, key),
                 "duplicate key (first given at line " + std::to_string(e.key_node.Mark().line + 1) +
                     ")");
      }
    }
    entries_.push_back({key, it->first, it->second});
  }
}


KeyRecorder::KeyRecorder() {
  if (active_recorder) throw std::logic_error("KeyRecorder: one at a time");
  active_recorder = this;
}

KeyRecorder::~KeyRecorder() { active_recorder = nullptr; }

void KeyRecorder::Record(const std::string& path, const KeyRecord& record) {
  if (!active_recorder) return;
  KeyRecord& k = active_recorder->keys_[path];
  if (k.type.empty() && !record.type.empty()) k = record;
}

YAML::Node MapReader::Get(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  Note(KeyPath(key), "", "", "");
  for (const Entry& e : entries_) {
    if (e.key == key) return e.value;
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

YAML::Node MapReader::Require(const std::string& key, const std::string& expected) {
  YAML::Node v = Get(key);
  if (!v.IsDefined()) src_->Fail(node_, KeyPath(key), "required key missing: expected " + expected);
  return v;
}

YAML::Node MapReader::At(const std::string& key) const {
  for (const Entry& e : entries_) {
    if (e.key == key) return e.value;
  }
  return node_;
}

void MapReader::Fail(const std::string& key, const std::string& what) const {
  src_->Fail(At(key), KeyPath(key), what);
}

bool MapReader::Read(const std::string& key, double* out, const Range& range) {
  Note(KeyPath(key), "number", FormatNumber(*out), RangeText(range));
  const YAML::Node v = Get(key);
  if (!v.IsDefined()) return false;
  *out = ReadDouble(*src_, v, KeyPath(key), range);
  return true;
}

bool MapReader::Read(const std::string& key, int* out, long long lo, long long hi) {
  Note(KeyPath(key), "integer", std::to_string(*out), IntRange(lo, hi));
  const YAML::Node v = Get(key);
  if (!v.IsDefined()) return false;
  *out = static_cast<int>(ReadInt(*src_, v, KeyPath(key), std::max<long long>(lo, INT_MIN),
                                  std::min<long long>(hi, INT_MAX)));
  return true;
}

bool MapReader::Read(const std::string& key, std::uint64_t* out) {
  Note(KeyPath(key), "integer", std::to_string(*out), ">= 0");
  const YAML::Node v = Get(key);
  if (!v.IsDefined()) return false;
  *out = ReadUInt64(*src_, v, KeyPath(key));
  return true;
}

bool MapReader::Read(const std::string& key, bool* out) {
  Note(KeyPath(key), "bool", *out ? "true" : "false", "");
  const YAML::Node v = Get(key);
  if (!v.IsDefined()) return false;
  *out = ReadBool(*src_, v, KeyPath(key));
  return true;
}

bool MapReader::Read(const std::string& key, std::string* out) {
  Note(KeyPath(key), "string", *out, "");
  const YAML::Node v = Get(key);
  if (!v.IsDefined()) return false;
  *out = ReadString(*src_, v, KeyPath(key));
  return true;
}

bool MapReader::Read(const std::string& key, Eigen::Vector3d* out, const Range& each) {
  Note(KeyPath(key), "[x, y, z]", VectorText(*out), RangeText(each).empty() ? "" : "each " + RangeText(each));
  const YAML::Node v = Get(key);
  if (!v.IsDefined()) return false;
  *out = ReadVector(*src_, v, KeyPath(key), 3, each);
  return true;
}

bool MapReader::Read(const std::string& key, PoseSpec* out) {
  Note(KeyPath(key), "pose", "{position: " + VectorText(out->position) + ", rpy: " + VectorText(out->rpy) + "}", "");
  if (!Has(key)) return false;
  MapReader pose = Map(key);
  pose.Read("position", &out->position, Range::Any());
  pose.Read("rpy", &out->rpy, Range::Any());
  pose.Finish();
  return true;
}

bool MapReader::ReadFile(const std::string& key, std::string* out, const std::string& what) {
  Note(KeyPath(key), "file", *out, "an existing file (relative to the scene's folder)");
  const YAML::Node v = Get(key);
  if (!v.IsDefined()) return false;
  *out = ReadExistingFile(*src_, v, KeyPath(key), what);
  return true;
}

MapReader MapReader::Map(const std::string& key) {
  Note(KeyPath(key), "map", "", "");
  return MapReader(*src_, Get(key), KeyPath(key));
}

void MapReader::Finish() const {
  for (const Entry& e : entries_) {
    if (std::find(known_.begin(), known_.end(), e.key) != known_.end()) continue;
    const std::string nearest = NearestKey(e.key, known_);
    std::string what = path_.empty() ? "unknown section" : "unknown key";
    if (!nearest.empty()) {
      what += " (did you mean '" + Child(path_, nearest) + "'?)";
    } else {
      std::string list;
      for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
      what += " (expected one of: " + list + ")";
    }
    src_->Fail(e.key_node, Child(path_, e.key), what);
  }
}

std::string NearestKey(const std::string& word, const std::vector<std::string>& candidates) {
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string a = lower(word);
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, a.size() / 3) + 1;
  for (const std::string& candidate : candidates) {
    const std::string b = lower(candidate);
    // Levenshtein distance, one row at a time
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
        diag = up;
      }
    }
    if (row[b.size()] < best_d) {
      best_d = row[b.size()];
      best = candidate;
    }
  }
  return best;
}

}  // namespace capsim::sim::scene_yaml
