// Scene section `contacts`: the friction coefficient of chosen pairs of bodies.
//   contacts:
//     - {between: [capsule, plate], friction: 0.45}
//     - {between: [tether, tether], friction: 0.2}     # the tether on itself (self contacts)
// Bodies: capsule, tether, the floor's name, a barrier's name; at least one of the two moves (the
// capsule or the tether); each pair at most once, in either order. A pair not listed takes the
// smaller of its two bodies' coefficients (scene/pair_friction.h). Only with physics.contact:
// soft (Bullet's contact rows combine the two coefficients by one global rule).
#include <set>
#include <utility>

#include "scene/scene_sections.h"

namespace capsim::sim {

using scene_yaml::MapReader;
using scene_yaml::Range;

void ParseContactsSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  scene->contacts.clear();
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsSequence()) {
    src.Fail(node, "contacts", "expected a list of {between: [body, body], friction: mu}, got " + scene_yaml::Describe(node));
  }
  if (!scene->physics.soft_contact && node.size() > 0) {
    src.Fail(node, "contacts", "expected only with physics.contact: soft (Bullet's contact rows combine two bodies' coefficients by one rule)");
  }
  std::set<std::string> bodies{"capsule", "tether", scene->floor.name};
  std::string names = "capsule, tether, " + scene->floor.name;
  for (const BarrierSpec& b : scene->barriers) {
    bodies.insert(b.name);
    names += ", " + b.name;
  }
  std::set<std::pair<std::string, std::string>> seen;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = scene_yaml::Index("contacts", i);
    MapReader r(src, node[i], path);
    PairFrictionSpec pair;
    const YAML::Node between = r.Require("between", "a list of the pair's two bodies");
    if (!between.IsSequence() || between.size() != 2 || !between[0].IsScalar() || !between[1].IsScalar()) {
      r.Fail("between", "expected [body, body], two of: " + names + "; got " + scene_yaml::Describe(between));
    }
    pair.a = between[0].Scalar();
    pair.b = between[1].Scalar();
    for (const std::string& name : {pair.a, pair.b}) {
      if (!bodies.count(name)) r.Fail("between", "expected bodies among " + names + ", got '" + name + "'");
    }
    const bool moves_a = pair.a == "capsule" || pair.a == "tether", moves_b = pair.b == "capsule" || pair.b == "tether";
    if (!moves_a && !moves_b) r.Fail("between", "expected the capsule or the tether in the pair (two static bodies never touch)");
    if (pair.a == "capsule" && pair.b == "capsule") r.Fail("between", "expected two different bodies (the capsule does not touch itself)");
    const std::pair<std::string, std::string> key = std::minmax(pair.a, pair.b);
    if (!seen.insert(key).second) r.Fail("between", "expected each pair once: [" + pair.a + ", " + pair.b + "] is listed before");
    if (!r.Read("friction", &pair.friction, Range::Closed(0, 10))) r.Require("friction", "the pair's Coulomb coefficient");
    r.Finish();
    pair.where = src.Where(node[i], path) + path;
    scene->contacts.push_back(pair);
  }
}

}  // namespace capsim::sim
