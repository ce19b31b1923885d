// Sweep planning (see sweep_plan.h).
#include "sweep/sweep_plan.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "scene/pair_friction.h"
#include "scene/scene.h"
#include "scene/scene_loader.h"
#include "sim/scene_validation.h"

namespace capsim::sim {
namespace {

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

bool ParseDouble(const std::string& s, double* v) {
  const std::string t = Trim(s);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(t.c_str(), &end);
  return errno == 0 && end == t.c_str() + t.size() && std::isfinite(*v);
}

bool ParseCount(const std::string& s, int* n) {
  const std::string t = Trim(s);
  if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 6) {
    return false;
  }
  *n = std::atoi(t.c_str());
  return true;
}

std::uint64_t Fnv(std::uint64_t h, const std::string& s) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return (h ^ 0xff) * 1099511628211ull;  // separator, so ("ab","c") != ("a","bc")
}

}  // namespace

std::string FormatSweepValue(double v) {
  // shortest of %.{1..17}g that reads back exactly, so 1e-4 prints as 0.0001, not 0.000100000...
  char buf[40];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

SweepAxis ParseSweepSet(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || Trim(assignment.substr(0, eq)).empty()) {
    throw SceneError("--set " + assignment + ": expected key.path=v1,v2,... or key.path=start:stop:count");
  }
  SweepAxis axis;
  axis.key = Trim(assignment.substr(0, eq));
  const std::string rhs = Trim(assignment.substr(eq + 1));
  const std::string where = "--set " + axis.key + ": ";
  if (rhs.empty()) throw SceneError(where + "empty value list");
  if (rhs[0] == '[' || rhs[0] == '{') {  // one YAML list or map
    axis.values.push_back(rhs);
    return axis;
  }
  if (rhs.find(':') != std::string::npos) {
    std::vector<std::string> parts = Split(rhs, ':');
    const bool log = Trim(parts[0]) == "log";
    if (log) parts.erase(parts.begin());
    double a, b;
    int n;
    if (parts.size() != 3 || !ParseDouble(parts[0], &a) || !ParseDouble(parts[1], &b) ||
        !ParseCount(parts[2], &n) || n < 2) {
      throw SceneError(where + "malformed range '" + rhs +
                       "': expected start:stop:count or log:start:stop:count (numbers, count >= 2)");
    }
    if (log && (a <= 0 || b <= 0)) {
      throw SceneError(where + "malformed range '" + rhs + "': log range needs start, stop > 0");
    }
    for (int i = 0; i < n; ++i) {
      const double f = static_cast<double>(i) / (n - 1);
      double v = log ? std::exp(std::log(a) + f * (std::log(b) - std::log(a))) : a + f * (b - a);
      if (i == 0) v = a;  // ends exactly as written
      if (i == n - 1) v = b;
      axis.values.push_back(FormatSweepValue(v));
    }
    return axis;
  }
  for (const std::string& v : Split(rhs, ',')) {
    const std::string t = Trim(v);
    if (t.empty()) throw SceneError(where + "empty value in list '" + rhs + "'");
    axis.values.push_back(t);
  }
  return axis;
}

void ParseShard(const std::string& text, int* index, int* count) {
  const auto slash = text.find('/');
  int i, n;
  if (slash == std::string::npos || !ParseCount(text.substr(0, slash), &i) ||
      !ParseCount(text.substr(slash + 1), &n) || n < 1) {
    throw SceneError("--shard " + text + ": expected I/N with integers N >= 1");
  }
  if (i >= n) {
    throw SceneError("--shard " + text + ": index out of range, expected 0 <= I < " + std::to_string(n));
  }
  *index = i;
  *count = n;
}

int SweepPlan::TotalRuns() const {
  long long n = trials;
  for (const SweepAxis& a : axes) n *= static_cast<long long>(a.values.size());
  return static_cast<int>(n);
}

SweepRun SweepPlan::Run(int index) const {
  SweepRun r;
  r.index = index;
  r.trial = index % trials;
  r.seed = base_seed + static_cast<std::uint64_t>(r.trial);
  int rest = index / trials;
  r.values.resize(axes.size());
  for (int a = static_cast<int>(axes.size()) - 1; a >= 0; --a) {
    const int n = static_cast<int>(axes[a].values.size());
    r.values[a] = axes[a].values[rest % n];
    rest /= n;
  }
  for (size_t a = 0; a < axes.size(); ++a) r.overrides.push_back(axes[a].key + "=" + r.values[a]);
  return r;
}

std::vector<int> SweepPlan::ShardRuns() const {
  std::vector<int> out;
  for (int i = shard_index; i < TotalRuns(); i += shard_count) out.push_back(i);
  return out;
}

SweepPlan MakeSweepPlan(const std::string& scene_path, const std::vector<std::string>& sets,
                        int trials, const std::string& shard) {
  SweepPlan plan;
  plan.scene_path = scene_path;
  if (trials < 1) throw SceneError("--trials " + std::to_string(trials) + ": expected >= 1");
  plan.trials = trials;
  if (!shard.empty()) ParseShard(shard, &plan.shard_index, &plan.shard_count);
  std::set<std::string> keys;
  long long total = trials;
  for (const std::string& s : sets) {
    plan.axes.push_back(ParseSweepSet(s));
    if (!keys.insert(plan.axes.back().key).second) {
      throw SceneError("--set " + plan.axes.back().key + ": given twice");
    }
    total *= static_cast<long long>(plan.axes.back().values.size());
    if (total > 10000000) throw SceneError("--set: more than 10^7 runs");
  }
  std::ifstream in(scene_path, std::ios::binary);
  if (!in) throw SceneError(scene_path + ": cannot read the scene file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Every value once through the loader (which also checks the scene itself) and the world's
  // construction, so that a value `capsim run` would reject stops the sweep before its first run.
  std::vector<std::string> base;
  for (const SweepAxis& a : plan.axes) base.push_back(a.key + "=" + a.values[0]);
  Scene first = LoadScene(scene_path, base);
  ValidateRunnable(first);
  plan.base_seed = first.run.seed;
  // a swept friction coefficient that no pair uses (masked by the other body's smaller one or a
  // contacts: entry) gives runs identical to each other: said before any run
  std::vector<std::vector<std::string>> masked(plan.axes.size());
  auto note_masked = [&](const Scene& scene, size_t a, size_t v) {
    for (const std::string& line : UnusedFrictions(scene))
      if (line.rfind(plan.axes[a].key + " ", 0) == 0) masked[a].push_back(plan.axes[a].values[v]);
  };
  for (size_t a = 0; a < plan.axes.size(); ++a) note_masked(first, a, 0);
  for (size_t a = 0; a < plan.axes.size(); ++a) {
    for (size_t v = 1; v < plan.axes[a].values.size(); ++v) {
      std::vector<std::string> o = base;
      o[a] = plan.axes[a].key + "=" + plan.axes[a].values[v];
      const Scene scene = LoadScene(scene_path, o);
      ValidateRunnable(scene);
      note_masked(scene, a, v);
    }
  }
  for (size_t a = 0; a < plan.axes.size(); ++a) {
    if (masked[a].empty()) continue;
    std::string values;
    for (const std::string& v : masked[a]) values += (values.empty() ? "" : ", ") + v;
    plan.notes.push_back("--set " + plan.axes[a].key + ": " + values +
                         " change no contact (each pair takes the other body's smaller coefficient or a contacts: "
                         "entry; capsim check lists the pairs): those runs differ in nothing but that value");
  }
  std::uint64_t h = 1469598103934665603ull;
  h = Fnv(h, text);
  for (const SweepAxis& a : plan.axes) {
    h = Fnv(h, a.key);
    for (const std::string& v : a.values) h = Fnv(h, v);
    h = Fnv(h, "|");
  }
  h = Fnv(h, std::to_string(trials));
  h = Fnv(h, std::to_string(plan.base_seed));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  plan.identity = hex;
  return plan;
}

}  // namespace capsim::sim
