// Pair friction coefficients (see pair_friction.h).
#include "scene/pair_friction.h"

#include <algorithm>

#include "scene/scene_yaml.h"

namespace capsim::sim {

double BodyFriction(const Scene& scene, const std::string& body) {
  if (body == "capsule") return scene.capsule.friction;
  if (body == "tether") return scene.tether.params.friction;
  if (body == scene.floor.name) return scene.floor.friction;
  for (const BarrierSpec& b : scene.barriers)
    if (b.name == body) return b.friction;
  return 0;
}

std::string BodyFrictionKey(const Scene& scene, const std::string& body) {
  if (body == "capsule" || body == "tether") return body + ".friction";
  if (body == scene.floor.name) return "floor.friction";
  for (std::size_t i = 0; i < scene.barriers.size(); ++i)
    if (scene.barriers[i].name == body) return scene_yaml::Index("barriers", i) + ".friction";
  return body;
}

PairFriction FrictionOfPair(const Scene& scene, const std::string& a, const std::string& b) {
  PairFriction p{a, b, std::min(BodyFriction(scene, a), BodyFriction(scene, b)), false};
  for (const PairFrictionSpec& c : scene.contacts) {
    if ((c.a == a && c.b == b) || (c.a == b && c.b == a)) {
      p.friction = c.friction;
      p.listed = true;
    }
  }
  return p;
}

std::vector<PairFriction> FrictionTable(const Scene& scene) {
  std::vector<std::string> statics{scene.floor.name};
  for (const BarrierSpec& b : scene.barriers) statics.push_back(b.name);
  std::vector<PairFriction> table;
  for (const char* moving : {"capsule", "tether"})
    for (const std::string& s : statics) table.push_back(FrictionOfPair(scene, moving, s));
  if (scene.physics.soft_contact && scene.tether.self_contact) {
    table.push_back(FrictionOfPair(scene, "tether", "capsule"));
    table.push_back(FrictionOfPair(scene, "tether", "tether"));
  }
  return table;
}

std::vector<std::string> UnusedFrictions(const Scene& scene) {
  const std::vector<PairFriction> table = FrictionTable(scene);
  std::vector<std::string> bodies{"capsule", "tether", scene.floor.name};
  for (const BarrierSpec& b : scene.barriers) bodies.push_back(b.name);
  std::vector<std::string> lines;
  for (const std::string& body : bodies) {
    const double mu = BodyFriction(scene, body);
    bool used = false;
    std::string masked_by;
    for (const PairFriction& p : table) {
      if (p.a != body && p.b != body) continue;
      const std::string& other = p.a == body ? p.b : p.a;
      if (!p.listed && mu <= BodyFriction(scene, other)) used = true;
      if (!masked_by.empty()) masked_by += ", ";
      masked_by += other + (p.listed ? " (contacts: " + scene_yaml::FormatNumber(p.friction) + ")"
                                     : " (" + scene_yaml::FormatNumber(BodyFriction(scene, other)) + ")");
    }
    if (!used && !masked_by.empty()) {
      lines.push_back(BodyFrictionKey(scene, body) + " " + scene_yaml::FormatNumber(mu) +
                      " changes no contact: each pair it is in takes the other body's smaller coefficient or a contacts: entry (" +
                      masked_by + ")");
    }
  }
  return lines;
}

}  // namespace capsim::sim
