// --set overrides on a scene's YAML tree (see scene_override.h).
// yaml-cpp nodes are handles: `a = b` on a bound handle overwrites the node it refers to, so the
// walk below rebinds with reset() and writes children only through parent[key] / push_back.
#include "scene/scene_override.h"

#include <cctype>

namespace capsim::sim {
namespace {

struct Segment {
  std::string key;   // map key, empty for an index
  long index = -1;   // list index, -1 for a key
  bool numeric = false;  // a ".3" segment: an index if the node is a list, else a key
};

[[noreturn]] void Fail(const std::string& file, const std::string& text, const std::string& what) {
  throw SceneError(file + ": --set " + text + ": " + what);
}

bool IsKeyChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
}

std::vector<Segment> ParseKeyPath(const std::string& file, const std::string& text,
                                  const std::string& key) {
  std::vector<Segment> out;
  std::size_t i = 0;
  const std::string bad = "expected a key path like tether.links or barriers[0].size, got '" + key + "'";
  while (i < key.size()) {
    if (key[i] == '[') {
      const std::size_t close = key.find(']', i);
      if (close == std::string::npos || close == i + 1 || out.empty()) Fail(file, text, bad);
      const std::string digits = key.substr(i + 1, close - i - 1);
      for (char c : digits) {
        if (!std::isdigit(static_cast<unsigned char>(c))) Fail(file, text, bad);
      }
      if (digits.size() > 6) Fail(file, text, bad);
      out.push_back({"", std::stol(digits), false});
      i = close + 1;
      if (i < key.size() && key[i] != '.' && key[i] != '[') Fail(file, text, bad);
      if (i < key.size() && key[i] == '.') ++i;
      continue;
    }
    std::size_t j = i;
    while (j < key.size() && IsKeyChar(key[j])) ++j;
    if (j == i) Fail(file, text, bad);
    const std::string word = key.substr(i, j - i);
    Segment s{word, -1, false};
    bool all_digits = word.size() <= 6;
    for (char c : word) all_digits = all_digits && std::isdigit(static_cast<unsigned char>(c));
    if (all_digits && !out.empty()) {
      s.numeric = true;
      s.index = std::stol(word);
    }
    out.push_back(s);
    i = j;
    if (i < key.size()) {
      if (key[i] == '.') {
        ++i;
        if (i == key.size()) Fail(file, text, bad);
      } else if (key[i] != '[') {
        Fail(file, text, bad);
      }
    }
  }
  if (out.empty()) Fail(file, text, bad);
  return out;
}

std::string Trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

}  // namespace

AppliedOverride ApplyOverride(YAML::Node* root, const std::string& assignment,
                              const std::string& file) {
  AppliedOverride applied;
  applied.text = assignment;
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) Fail(file, assignment, "expected key.path=value");
  const std::string key = Trim(assignment.substr(0, eq));
  const std::string value_text = assignment.substr(eq + 1);
  const std::vector<Segment> segments = ParseKeyPath(file, assignment, key);

  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    Fail(file, assignment, "the value is not valid YAML (" + e.msg + ")");
  }

  if (!root->IsDefined() || root->IsNull()) *root = YAML::Node(YAML::NodeType::Map);
  if (!root->IsMap()) Fail(file, assignment, "the scene is not a map of sections");

  YAML::Node cur;
  cur.reset(*root);
  std::string path;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const Segment& s = segments[k];
    const bool last = k + 1 == segments.size();
    const bool as_index = s.index >= 0 && (!s.numeric || cur.IsSequence());
    const std::string child_path =
        as_index ? path + "[" + std::to_string(s.index) + "]" : (path.empty() ? s.key : path + "." + s.key);
    // the next segment decides what a missing intermediate becomes: a list for an index
    const bool next_is_index = !last && segments[k + 1].index >= 0 && !segments[k + 1].numeric;
    if (as_index) {
      if (!cur.IsSequence()) {
        Fail(file, assignment, path + " is not a list, so " + child_path + " does not exist");
      }
      const std::size_t size = cur.size();
      if (static_cast<std::size_t>(s.index) > size) {
        Fail(file, assignment, child_path + ": index past the end of " + path + " (" +
                                   std::to_string(size) + " elements; " +
                                   std::to_string(size) + " appends one)");
      }
      if (static_cast<std::size_t>(s.index) == size) {
        cur.push_back(last ? value : YAML::Node(next_is_index ? YAML::NodeType::Sequence
                                                              : YAML::NodeType::Map));
        applied.created.push_back(child_path);
      } else if (last) {
        cur[static_cast<std::size_t>(s.index)] = value;
      }
      if (!last) {
        YAML::Node next = cur[static_cast<std::size_t>(s.index)];
        cur.reset(next);
      }
    } else {
      if (!cur.IsMap()) {
        Fail(file, assignment, (path.empty() ? std::string("the scene") : path) +
                                   " is not a map, so it has no key '" + s.key + "'");
      }
      if (last) {
        if (!cur[s.key].IsDefined()) applied.created.push_back(child_path);
        cur[s.key] = value;
      } else {
        YAML::Node next = cur[s.key];
        if (!next.IsDefined() || next.IsNull()) {
          cur[s.key] = YAML::Node(next_is_index ? YAML::NodeType::Sequence : YAML::NodeType::Map);
          applied.created.push_back(child_path);
          next.reset(cur[s.key]);
        }
        cur.reset(next);
      }
    }
    path = child_path;
  }
  applied.key_path = path;
  return applied;
}

}  // namespace capsim::sim
