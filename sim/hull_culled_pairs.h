#pragma once
// A static triangle mesh is tested in Bullet by its BVH: every triangle under the other body's
// bounding box gets its own GJK. An arm link's box is loose (a rotated hull's box), and over a
// phantom that spans the workspace it holds thousands of triangles every step: that was 80 % of
// a step of scenes/colon.yaml, though the EPM hovers 4 cm above the lumen. A mesh lies inside its
// convex hull, so a convex body (or every child of a compound) separated from the hull is
// separated from the mesh: the near callback installed here tests that first (one GJK per child,
// against the hull's vertices) and hands the pair to Bullet's own near callback only when it
// might touch. A skipped pair's manifolds are cleared, as Bullet would have refreshed them away,
// so that no contact point of an earlier step stays behind.
class btCollisionDispatcher;
class btCollisionObject;
class btConvexHullShape;

namespace capsim::sim {

// The mesh object's hull (kept alive by the caller; stored as the object's user pointer).
void SetMeshHull(btCollisionObject* mesh_object, const btConvexHullShape* hull);
// On the world's dispatcher, before the first step.
void InstallHullCulledNearCallback(btCollisionDispatcher* dispatcher);

}  // namespace capsim::sim
