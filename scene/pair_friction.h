#pragma once
// The friction coefficient each pair of bodies' contacts use: the scene's `contacts:` entry for the
// pair, else the smaller of the two bodies' own coefficients (as ODE, the paper's engine, combines
// them). Bodies: "capsule", "tether", the floor's name, the barriers' names.
#include <string>
#include <vector>

#include "scene/scene.h"

namespace capsim::sim {

struct PairFriction {
  std::string a, b;
  double friction = 0;
  bool listed = false;  // from contacts:, else the smaller of the two
};

// A body's own coefficient and the scene key that sets it ("capsule.friction", "barriers[1].friction").
double BodyFriction(const Scene& scene, const std::string& body);
std::string BodyFrictionKey(const Scene& scene, const std::string& body);
PairFriction FrictionOfPair(const Scene& scene, const std::string& a, const std::string& b);
// Every pair whose contacts the scene's physics has: the capsule and the tether against the floor
// and each barrier, and with the self contacts the tether against itself and the capsule.
std::vector<PairFriction> FrictionTable(const Scene& scene);
// One line per body coefficient that no pair uses (every pair it is in is listed in contacts:, or
// takes the other body's smaller coefficient): a --set or a sweep of it cannot change the run.
std::vector<std::string> UnusedFrictions(const Scene& scene);

}  // namespace capsim::sim
