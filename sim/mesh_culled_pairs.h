#pragma once
// A static triangle mesh is tested in Bullet by its BVH: every triangle under the other body's
// bounding box gets its own GJK. An arm link's box is loose (a rotated hull's box), and over a
// phantom that spans the workspace it holds thousands of triangles every step: that was 80 % of
// a step of scenes/colon.yaml, though the EPM hovers 4 cm above the lumen. A mesh lies inside its
// bounding box (in its own frame), so a convex body (or every child of a compound) separated
// from that box is separated from the mesh: the near callback installed here tests that first
// (one GJK per child against a box; the mesh's convex hull would be tighter, but its hundreds of
// vertices made the test itself a third of the step) and hands the pair to Bullet's own near
// callback only when it might touch. A skipped pair's manifolds are cleared, as Bullet would have
// refreshed them away, so that no contact point of an earlier step stays behind. Pairs of the
// soft contacts' bodies (tether::IsChainPair) are left to their own pass.
#include <bullet/LinearMath/btTransform.h>

class btBoxShape;
class btCollisionDispatcher;
class btCollisionObject;

namespace capsim::sim {

// A mesh's bounding box: its shape and pose in the mesh's frame.
struct MeshBound {
  const btBoxShape* box = nullptr;
  btTransform X_MB = btTransform::getIdentity();
};

// The mesh object's bound (kept alive by the caller; stored as the object's user pointer).
void SetMeshBound(btCollisionObject* mesh_object, const MeshBound* bound);
// On the world's dispatcher, before the first step.
void InstallMeshCulledNearCallback(btCollisionDispatcher* dispatcher);

}  // namespace capsim::sim
