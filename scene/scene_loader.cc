// The scene loader: YAML text -> overrides -> section parsers -> checks across sections.
#include "scene/scene_loader.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "scene/scene_sections.h"
#include "scene/scene_yaml.h"

namespace capsim::sim {
namespace {

using scene_yaml::FormatNumber;
using scene_yaml::SourceInfo;

// The node at a dotted key path (maps only), or the deepest existing ancestor: for messages.
YAML::Node NodeAt(const YAML::Node& root, const std::string& path) {
  YAML::Node cur;
  cur.reset(root);
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur.IsMap()) break;
    const YAML::Node& const_cur = cur;  // const lookup: never inserts
    const YAML::Node next = const_cur[key];
    if (!next.IsDefined()) break;
    cur.reset(next);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return cur;
}

// Signed distance from point p (world) to a box: negative inside.
double SignedDistanceToBox(const BarrierSpec& box, const Eigen::Vector3d& p_WQ) {
  const Eigen::Vector3d p_BQ = box.pose.ToIsometry().inverse() * p_WQ;
  const Eigen::Vector3d q = p_BQ.cwiseAbs() - 0.5 * box.size;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// Smallest signed distance from the capsule's axis segment to a box. The signed distance to a
// convex set is convex, so along the segment it has one minimum: golden-section search finds it.
double CapsuleAxisDistanceToBox(const CapsuleSpec& capsule, const BarrierSpec& box) {
  const Eigen::Isometry3d X_WC = capsule.initial.ToIsometry();
  const double half = 0.5 * capsule.length - capsule.radius;
  auto dist = [&](double s) {
    return SignedDistanceToBox(box, X_WC * Eigen::Vector3d(0, 0, s * half));
  };
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double a = -1, b = 1;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = dist(c), fd = dist(d);
  for (int i = 0; i < 80; ++i) {
    if (fc < fd) {
      b = d; d = c; fd = fc; c = b - g * (b - a); fc = dist(c);
    } else {
      a = c; c = d; fc = fd; d = a + g * (b - a); fd = dist(d);
    }
  }
  return std::min({dist(-1), dist(1), fc, fd});
}

// Checks that need more than one section.
void CheckAcrossSections(const SourceInfo& src, const YAML::Node& root, const Scene& scene) {
  // a start inside a box would be pushed out violently by the contact solver on the first step
  constexpr double kPenetrationTolerance = 1e-4;  // m; contact solvers settle at ~1e-5 m overlaps
  // boxes here; the other shapes are checked by the world that is built from them
  // (sim::World: the first contact search)
  std::vector<const BarrierSpec*> boxes{&scene.floor};
  for (const BarrierSpec& b : scene.barriers)
    if (b.shape == BarrierSpec::Shape::kBox) boxes.push_back(&b);
  const YAML::Node capsule_node = NodeAt(root, "capsule.initial");
  for (const BarrierSpec* box : boxes) {
    const double gap = CapsuleAxisDistanceToBox(scene.capsule, *box) - scene.capsule.radius;
    if (gap < -kPenetrationTolerance) {
      src.Fail(capsule_node, "capsule.initial",
               "the capsule starts " + FormatNumber(-gap * 1e3) + " mm inside '" + box->name +
                   "' (at most " + FormatNumber(kPenetrationTolerance * 1e3) + " mm allowed)");
    }
  }
  const Eigen::Vector3d p_WRoot = scene.tether.anchor.position;
  for (const BarrierSpec* box : boxes) {
    if (SignedDistanceToBox(*box, p_WRoot) < -kPenetrationTolerance) {
      src.Fail(NodeAt(root, "tether.anchor"), "tether.anchor",
               "the tether root lies inside '" + box->name + "'");
    }
  }
  // the tether is inextensible: its root must be within reach of the capsule's rear end
  const Eigen::Isometry3d X_WC = scene.capsule.initial.ToIsometry();
  const Eigen::Vector3d p_WRear = X_WC * Eigen::Vector3d(0, 0, -0.5 * scene.capsule.length);
  const double span = (p_WRear - p_WRoot).norm();
  if (span > scene.tether.params.length * (1 + 1e-9)) {
    src.Fail(NodeAt(root, "tether.length"), "tether.length",
             "expected at least the distance from tether.anchor to the capsule's rear end (" +
                 FormatNumber(span) + " m), got " + FormatNumber(scene.tether.params.length));
  }
}

// Counts the documents of a YAML stream without building them, recording where each starts.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// A scene is one YAML document. yaml-cpp's own LoadAll cannot be used to check that: on a token
// that starts no node (a lone ',' is one) its parser reports an empty document without consuming
// the token, so LoadAll's loop never ends and allocates a node each turn. The parser is asked for
// two documents at most; a second that starts where the first did is that token.
void CheckOneDocument(const std::string& yaml, const std::string& file) {
  std::istringstream in(yaml);
  YAML::Parser parser(in);
  DocumentStarts docs;
  while (docs.starts.size() < 2 && parser.HandleNextDocument(docs)) {
  }
  if (docs.starts.size() < 2) return;
  const YAML::Mark& second = docs.starts[1];
  const std::string at = file + ":" + std::to_string(second.line + 1) + ":" +
                         std::to_string(second.column + 1) + ": ";
  if (second.pos == docs.starts[0].pos) {
    throw SceneError(at + "malformed YAML: a character that starts no value (expected a map of sections)");
  }
  throw SceneError(at + "expected one YAML document, got more ('---' starts another)");
}

std::string AbsoluteFolder(const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(file), ec);
  return p.lexically_normal().parent_path().string();
}

}  // namespace

Scene LoadSceneFromString(const std::string& yaml, const std::string& file,
                          const std::vector<std::string>& overrides) {
  SourceInfo src(file, AbsoluteFolder(file));
  YAML::Node root;
  try {
    CheckOneDocument(yaml, file);
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw SceneError(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  }
  if (root.IsDefined() && !root.IsNull() && !root.IsMap()) {
    src.Fail(root, "", "expected a map of sections (arm, epm, capsule, ...), got " +
                           scene_yaml::Describe(root));
  }
  for (const std::string& assignment : overrides) {
    AppliedOverride applied = ApplyOverride(&root, assignment, file);
    src.AddOverride(applied.key_path, applied.text, applied.created);
  }

  Scene scene;
  namespace fs = std::filesystem;
  std::error_code ec;
  scene.file = fs::absolute(fs::path(file), ec).lexically_normal().string();
  scene_yaml::MapReader top(src, root, "");
  std::vector<YAML::Node> nodes;
  for (const SceneSection& section : SceneSections()) nodes.push_back(top.Get(section.name));
  top.Finish();  // an unknown section is reported before anything inside the known ones
  for (std::size_t i = 0; i < SceneSections().size(); ++i) {
    SceneSections()[i].parse(src, nodes[i], &scene);
  }
  CheckAcrossSections(src, root, scene);
  return scene;
}

Scene LoadScene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec)) {
    throw SceneError(path + ": cannot read the scene file (expected a readable YAML file)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return LoadSceneFromString(text.str(), path, overrides);
}

}  // namespace capsim::sim
