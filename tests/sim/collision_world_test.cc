// The one Bullet collision world of a scene: every body has its object there (the floor and the
// barriers, the tether's links and the capsule, the arm's links and the EPM), and the soft
// contacts' candidates are exactly the pairs of its broadphase, which are the pairs of bounds that
// overlap (checked against every pair by brute force, on the colon's mesh and on the sine's plate).
#include <set>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include <bullet/BulletCollision/BroadphaseCollision/btBroadphaseProxy.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <bullet/LinearMath/btAabbUtil2.h>

#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "sim/world.h"
#include "tether/chain_colliders.h"
#include "tether/collision_groups.h"

namespace capsim::sim {
namespace {

struct SceneWorld {
  explicit SceneWorld(const std::string& name)
      : scene(LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/" + name)),
        arm{LoadSceneChain(scene), {}},
        world(scene, &arm) {}
  Scene scene;
  ArmModel arm;
  World world;
};

int CountGroup(const btCollisionWorld& w, int group) {
  int n = 0;
  for (int i = 0; i < w.getNumCollisionObjects(); ++i)
    n += w.getCollisionObjectArray()[i]->getBroadphaseHandle()->m_collisionFilterGroup == group;
  return n;
}

TEST(CollisionWorld, EveryBodyIsAnObjectOfTheOneBulletWorld) {
  for (const char* name : {"sine.yaml", "colon.yaml"}) {
    SCOPED_TRACE(name);
    SceneWorld s(name);
    const btCollisionWorld& w = *s.world.bullet_world();
    ASSERT_NE(s.world.arm(), nullptr);
    const int statics = CountGroup(w, tether::kGroupStatic);
    const int chain = CountGroup(w, tether::kGroupChain);
    const int arm = CountGroup(w, tether::kGroupArm);
    EXPECT_EQ(statics, 1 + static_cast<int>(s.scene.barriers.size()));
    EXPECT_EQ(chain, s.scene.tether.params.links + 1);  // the links and the capsule
    EXPECT_GE(arm, 7);  // the arm's six moving links and the EPM at least
    EXPECT_EQ(statics + chain + arm, w.getNumCollisionObjects());
  }
}

// After the last step's update: the broadphase's pairs of the chain's bodies with the static
// bodies are every pair whose bounds (as the broadphase holds them) overlap, and no other (but
// within the sweep and prune's quantization, 0.5 um, rounded outward).
void ExpectNearStaticsAreTheOverlappingBounds(const World& world) {
  const tether::ChainColliders* chain = world.tether().soft_contacts()->chain();
  ASSERT_NE(chain, nullptr);
  const btCollisionWorld& w = *world.bullet_world();
  std::vector<const btCollisionObject*> chain_objects, statics;
  for (int i = 0; i < w.getNumCollisionObjects(); ++i) {
    const btCollisionObject* o = w.getCollisionObjectArray()[i];
    const int group = o->getBroadphaseHandle()->m_collisionFilterGroup;
    if (group == tether::kGroupChain) chain_objects.push_back(o);
    if (group == tether::kGroupStatic) statics.push_back(o);
  }
  ASSERT_EQ(chain_objects.size(), chain->bodies().size());
  int pairs = 0;
  for (std::size_t b = 0; b < chain_objects.size(); ++b) {
    const btBroadphaseProxy* p = chain_objects[b]->getBroadphaseHandle();
    std::set<const btCollisionObject*> overlapping, within_quantization;
    const btVector3 q_grow(1e-6, 1e-6, 1e-6);
    for (const btCollisionObject* s : statics) {
      const btBroadphaseProxy* q = s->getBroadphaseHandle();
      if (TestAabbAgainstAabb2(p->m_aabbMin, p->m_aabbMax, q->m_aabbMin, q->m_aabbMax)) overlapping.insert(s);
      if (TestAabbAgainstAabb2(p->m_aabbMin - q_grow, p->m_aabbMax + q_grow, q->m_aabbMin, q->m_aabbMax))
        within_quantization.insert(s);
    }
    const std::vector<const btCollisionObject*>& near = chain->near_statics(chain_objects[b]->getUserIndex());
    const std::set<const btCollisionObject*> found(near.begin(), near.end());
    EXPECT_EQ(found.size(), near.size()) << "body " << b << ": a static body paired twice";
    for (const btCollisionObject* s : overlapping) EXPECT_TRUE(found.count(s)) << "body " << b << ": a pair missing";
    for (const btCollisionObject* s : found) EXPECT_TRUE(within_quantization.count(s)) << "body " << b << ": a pair too many";
    const std::set<const btCollisionObject*>& expected = overlapping;
    pairs += static_cast<int>(expected.size());
  }
  EXPECT_GT(pairs, 0);  // the tether and the capsule lie on something
}

TEST(CollisionWorld, TheSoftContactsCandidatesAreTheBroadphasePairsOfOverlappingBounds) {
  for (const char* name : {"sine.yaml", "colon.yaml"}) {
    SCOPED_TRACE(name);
    SceneWorld s(name);
    for (int step = 0; step < 400; ++step) {
      s.world.SetJointTargets(s.scene.arm.q0);
      ASSERT_TRUE(s.world.Step().ok());
      if (step % 100 == 99) ExpectNearStaticsAreTheOverlappingBounds(s.world);
    }
  }
}

}  // namespace
}  // namespace capsim::sim
