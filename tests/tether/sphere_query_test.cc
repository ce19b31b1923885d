// Sphere queries through Bullet's dispatcher (tether/sphere_query.h) against closed forms for
// every obstacle shape, and the closed-form sphere-box distance the soft contacts use for boxes
// (tether/soft_contacts.h) against Bullet's own sphere-box algorithm.
//
// Tolerances. Bullet's sphere-box and sphere-triangle tests are closed forms: 1e-12 m. GJK (the
// other convex shapes) stops when the distance improves by less than a relative 1e-6 of its
// squared size in double precision: 1e-9 m on the few-cm distances here, a thousand times below
// the soft contacts' micrometre penetrations. Normals to 1e-6 rad for the same reason.
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <bullet/BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <bullet/BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <bullet/BulletCollision/CollisionShapes/btBoxShape.h>
#include <bullet/BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <bullet/BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <bullet/BulletCollision/CollisionShapes/btCylinderShape.h>
#include <bullet/BulletCollision/CollisionShapes/btSphereShape.h>
#include <bullet/BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <bullet/BulletCollision/CollisionShapes/btTriangleMesh.h>

#include "tether/bullet_convert.h"
#include "tether/soft_contacts.h"
#include "tether/sphere_query.h"

namespace capsim::tether {
namespace {

struct Query {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDispatcherInfo info;
  btCollisionObject object;

  Query(btCollisionShape* shape, const Eigen::Isometry3d& X_WB) {
    object.setCollisionShape(shape);
    object.setWorldTransform(ToBullet(X_WB));
  }
  std::vector<Eigen::Vector3d> triangle_normals_W;  // one-sided triangles, if any
  std::vector<SphereContact> Run(const Eigen::Vector3d& c, double r, double gap = 0.1, int max_points = 4) {
    std::vector<SphereContact> out;
    QuerySphere(&dispatcher, info, object, c, r, gap, max_points, &out,
                triangle_normals_W.empty() ? nullptr : &triangle_normals_W);
    return out;
  }
};

Eigen::Isometry3d SomePose() {
  Eigen::Isometry3d X = Eigen::Isometry3d(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  X.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
  return X;
}

TEST(SphereQuery, BoxClosedFormEqualsBulletsSphereBoxOnItsFaces) {
  // random spheres outside and inside a rotated box, each nearest a face (not within 1 mm of an
  // edge, where Bullet's margin would round it: its margin is 0 here, so edges agree too)
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  ContactBox box;
  box.X_WB = SomePose();
  box.half_extents = Eigen::Vector3d(0.04, 0.02, 0.01);
  btBoxShape shape(ToBullet(box.half_extents));
  shape.setMargin(0);
  Query q(&shape, box.X_WB);
  int compared = 0, inside = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d p_B(0.06 * u(rng), 0.04 * u(rng), 0.03 * u(rng));
    const double r = 0.002 + 0.003 * (u(rng) + 1);
    const Eigen::Vector3d c = box.X_WB * p_B;
    const SphereBoxDistance ours = DistanceSphereBox(box, c, r);
    if (ours.distance > 0.05) continue;
    const std::vector<SphereContact> bullet = q.Run(c, r);
    ASSERT_EQ(bullet.size(), 1u) << "trial " << trial;
    // with the centre inside the box Bullet's penetration branch loses digits in the point's
    // tangential position (1e-8 m seen): the lever arm of the force, irrelevant at 1e-6 m
    const bool centre_inside = (p_B.cwiseAbs() - box.half_extents).maxCoeff() < 0;
    EXPECT_NEAR(bullet[0].distance, ours.distance, centre_inside ? 1e-11 : 1e-12) << "trial " << trial;
    EXPECT_LT((bullet[0].normal_W - ours.normal_W).norm(), centre_inside ? 1e-9 : 1e-12) << "trial " << trial;
    EXPECT_LT((bullet[0].point_W - ours.surface_point_W).norm(), centre_inside ? 1e-6 : 1e-12) << "trial " << trial;
    ++compared;
    inside += centre_inside;
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(inside, 20);  // the penetration branch was exercised
}

TEST(SphereQuery, ConvexShapesMatchTheirClosedForms) {
  const Eigen::Isometry3d X = SomePose();
  const Eigen::Matrix3d R = X.linear();
  const double r = 0.003;
  {  // sphere of radius 0.02: distance |c - o| - 0.02 - r
    btSphereShape s(0.02);
    Query q(&s, X);
    for (const Eigen::Vector3d& dir : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -0.4, 0.5).normalized()}) {
      for (double gap : {0.004, 0.0, -0.001}) {
        const Eigen::Vector3d c = X * ((0.02 + r + gap) * dir);
        const auto hits = q.Run(c, r);
        ASSERT_EQ(hits.size(), 1u);
        EXPECT_NEAR(hits[0].distance, gap, 1e-9);
        EXPECT_LT((hits[0].normal_W - R * dir).norm(), 1e-6);
        EXPECT_LT((hits[0].point_W - X * (0.02 * dir)).norm(), 1e-8);
      }
    }
  }
  {  // cylinder along Bz, radius 0.02, length 0.06, rims rounded by 0.5 mm: the closed form
     // exactly; Bullet's GJK to 1e-5 m and 0.03 rad only (it stops short on the curved side)
    ContactCylinder cyl;
    cyl.X_WB = X;
    cyl.radius = 0.02;
    cyl.half_length = 0.03;
    cyl.rounding = 5e-4;
    btCylinderShapeZ s(btVector3(0.02, 0.02, 0.03));
    s.setMargin(5e-4);
    Query q(&s, X);
    for (double gap : {0.002, -0.0005}) {
      // beside the curved side, mid-height
      const Eigen::Vector3d dir = Eigen::Vector3d(0.6, 0.8, 0);
      Eigen::Vector3d c = X * ((0.02 + r + gap) * dir + Eigen::Vector3d(0, 0, 0.01));
      SphereBoxDistance exact = DistanceSphereCylinder(cyl, c, r);
      EXPECT_NEAR(exact.distance, gap, 1e-15);
      EXPECT_LT((exact.normal_W - R * dir).norm(), 1e-13);
      EXPECT_LT((exact.surface_point_W - X * (0.02 * dir + Eigen::Vector3d(0, 0, 0.01))).norm(), 1e-13);
      auto hits = q.Run(c, r, 0.003);
      ASSERT_EQ(hits.size(), 1u);
      EXPECT_NEAR(hits[0].distance, gap, 1e-5);
      EXPECT_LT((hits[0].normal_W - R * dir).norm(), 0.03);
      // above the flat end, off the axis: both exact
      c = X * Eigen::Vector3d(0.005, -0.004, 0.03 + r + gap);
      exact = DistanceSphereCylinder(cyl, c, r);
      EXPECT_NEAR(exact.distance, gap, 1e-15);
      EXPECT_LT((exact.normal_W - R.col(2)).norm(), 1e-13);
      hits = q.Run(c, r);
      ASSERT_EQ(hits.size(), 1u);
      EXPECT_NEAR(hits[0].distance, gap, 1e-9);
      EXPECT_LT((hits[0].normal_W - R.col(2)).norm(), 1e-6);
    }
    // past a rim, diagonally: the rounding's centre circle at radius 0.0195, height 0.0295
    const Eigen::Vector3d out_dir = Eigen::Vector3d(0.6, 0, 0.8);
    const Eigen::Vector3d rim_B(0.0195, 0, 0.0295);
    const SphereBoxDistance exact = DistanceSphereCylinder(cyl, X * Eigen::Vector3d(rim_B + (5e-4 + r + 0.001) * out_dir), r);
    EXPECT_NEAR(exact.distance, 0.001, 1e-15);
    EXPECT_LT((exact.normal_W - R * out_dir).norm(), 1e-13);
    // inside, nearer the side than the end
    const SphereBoxDistance inside = DistanceSphereCylinder(cyl, X * Eigen::Vector3d(0, 0.017, 0.0), r);
    EXPECT_NEAR(inside.distance, -(0.003 + r), 1e-15);
    EXPECT_LT((inside.normal_W - R.col(1)).norm(), 1e-13);
  }
  {  // plane z = 0 of B: distance from the centre's height
    btStaticPlaneShape s(btVector3(0, 0, 1), 0);
    Query q(&s, X);
    for (double gap : {0.003, -0.0002}) {
      const auto hits = q.Run(X * Eigen::Vector3d(0.5, -2, r + gap), r);
      ASSERT_EQ(hits.size(), 1u);
      EXPECT_NEAR(hits[0].distance, gap, 1e-12);
      EXPECT_LT((hits[0].normal_W - R.col(2)).norm(), 1e-12);
    }
  }
  {  // a convex hull of a cube's corners is that cube (margin 1e-5 grows it by that much)
    btConvexHullShape s;
    for (int k = 0; k < 8; ++k) s.addPoint(btVector3(k & 1 ? 0.01 : -0.01, k & 2 ? 0.01 : -0.01, k & 4 ? 0.01 : -0.01));
    s.setMargin(1e-5);
    Query q(&s, X);
    const auto hits = q.Run(X * Eigen::Vector3d(0.002, 0.003, 0.01 + r + 0.001), r);
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_NEAR(hits[0].distance, 0.001 - 1e-5, 1e-9);
    EXPECT_LT((hits[0].normal_W - R.col(2)).norm(), 1e-6);
  }
}

// A closed cube of side 0.02 centred on B as 12 triangles (outward, counter-clockwise).
std::unique_ptr<btTriangleMesh> CubeTriangles(std::vector<Eigen::Vector3d>* normals_B) {
  auto mesh = std::make_unique<btTriangleMesh>(true, false);
  auto v = [](int k) { return btVector3(k & 1 ? 0.01 : -0.01, k & 2 ? 0.01 : -0.01, k & 4 ? 0.01 : -0.01); };
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    mesh->addTriangle(v(f[0]), v(f[1]), v(f[2]), false);
    mesh->addTriangle(v(f[0]), v(f[2]), v(f[3]), false);
    const Eigen::Vector3d n = ToEigen((v(f[1]) - v(f[0])).cross(v(f[2]) - v(f[0]))).normalized();
    normals_B->push_back(n);
    normals_B->push_back(n);
  }
  return mesh;
}

// The cube above as a static mesh at SomePose(), queried one-sided (with its triangles' normals).
struct MeshCube {
  const Eigen::Isometry3d X = SomePose();
  std::vector<Eigen::Vector3d> normals_B;
  std::unique_ptr<btTriangleMesh> triangles = CubeTriangles(&normals_B);
  btBvhTriangleMeshShape shape{triangles.get(), true};
  Query q{&shape, X};
  MeshCube() {
    shape.setMargin(0);
    for (const Eigen::Vector3d& n : normals_B) q.triangle_normals_W.push_back(X.linear() * n);
  }
};

TEST(SphereQuery, TriangleMeshCubeMatchesTheBoxAndGivesOneContactPerPlace) {
  MeshCube cube;
  const Eigen::Isometry3d& X = cube.X;
  Query& q = cube.q;
  ContactBox box;
  box.X_WB = X;
  box.half_extents = Eigen::Vector3d::Constant(0.01);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const double r = 0.003;
  int compared = 0;
  for (int trial = 0; trial < 500; ++trial) {
    // outside the cube, within 4 mm of it: over faces, edges and corners (the diagonal of a
    // face, where two triangles meet, included)
    const Eigen::Vector3d p_B(0.016 * u(rng), 0.016 * u(rng), 0.016 * u(rng));
    if ((p_B.cwiseAbs() - box.half_extents).maxCoeff() <= 0) continue;
    const Eigen::Vector3d c = X * p_B;
    const SphereBoxDistance ours = DistanceSphereBox(box, c, r);
    if (ours.distance > 0.004) continue;
    const auto hits = q.Run(c, r, 0.005);
    ASSERT_GE(hits.size(), 1u) << "trial " << trial;
    EXPECT_NEAR(hits[0].distance, ours.distance, 1e-12) << "trial " << trial;
    EXPECT_LT((hits[0].point_W - ours.surface_point_W).norm(), 1e-12) << "trial " << trial;
    // the other triangles at that edge or corner touch at the same point: merged into one; the
    // backs of the faces beyond an edge do not count
    EXPECT_EQ(hits.size(), 1u) << "trial " << trial << " p_B " << p_B.transpose() << " d " << ours.distance
                               << " second " << hits.back().distance << " n_B "
                               << (X.linear().transpose() * hits.back().normal_W).transpose() << " tri " << hits.back().triangle;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TEST(SphereQuery, ACornerOfTwoMeshWallsGivesTwoContacts) {
  // an L of two 0.1 m squares: the floor z = 0 (up) and the wall x = 0 (facing +x)
  btTriangleMesh mesh(true, false);
  mesh.addTriangle(btVector3(0, -0.05, 0), btVector3(0.1, -0.05, 0), btVector3(0.1, 0.05, 0), false);
  mesh.addTriangle(btVector3(0, -0.05, 0), btVector3(0.1, 0.05, 0), btVector3(0, 0.05, 0), false);
  mesh.addTriangle(btVector3(0, -0.05, 0), btVector3(0, 0.05, 0.1), btVector3(0, -0.05, 0.1), false);
  mesh.addTriangle(btVector3(0, -0.05, 0), btVector3(0, 0.05, 0), btVector3(0, 0.05, 0.1), false);
  btBvhTriangleMeshShape s(&mesh, true);
  s.setMargin(0);
  Query q(&s, Eigen::Isometry3d::Identity());
  const double r = 0.003;
  const auto hits = q.Run(Eigen::Vector3d(0.0025, 0.01, 0.0028), r, 0.001);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NEAR(hits[0].distance, 0.0025 - r, 1e-12);  // the wall is nearer: first
  EXPECT_LT((hits[0].normal_W - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_NEAR(hits[1].distance, 0.0028 - r, 1e-12);
  EXPECT_LT((hits[1].normal_W - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // max_points caps them, deepest kept
  EXPECT_EQ(q.Run(Eigen::Vector3d(0.0025, 0.01, 0.0028), r, 0.001, 1).size(), 1u);
  // beyond the gap asked for: nothing
  EXPECT_TRUE(q.Run(Eigen::Vector3d(0.05, 0.01, r + 0.0011), r, 0.001).empty());
}

// The mesh query calls Bullet's sphere-triangle test per triangle itself; the dispatcher's
// convex-concave algorithm (what a collision world runs) must find the same points.
TEST(SphereQuery, MeshQueryEqualsBulletsConvexConcaveAlgorithm) {
  MeshCube cube;
  const Eigen::Isometry3d& X = cube.X;
  Query& q = cube.q;
  const btBvhTriangleMeshShape& s = cube.shape;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const double r = 0.003, gap = 0.002;
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d c = X * Eigen::Vector3d(0.016 * u(rng), 0.016 * u(rng), 0.016 * u(rng));
    // the dispatcher's algorithm, the sphere grown by the gap (every point within it penetrates)
    btSphereShape sphere(r + gap);
    btCollisionObject probe;
    probe.setCollisionShape(&sphere);
    btTransform T = btTransform::getIdentity();
    T.setOrigin(ToBullet(c));
    probe.setWorldTransform(T);
    btCollisionObjectWrapper a(nullptr, &sphere, &probe, T, -1, -1);
    btCollisionObjectWrapper b(nullptr, &s, &q.object, q.object.getWorldTransform(), -1, -1);
    btCollisionAlgorithm* algorithm = q.dispatcher.findAlgorithm(&a, &b, nullptr, BT_CLOSEST_POINT_ALGORITHMS);
    ASSERT_NE(algorithm, nullptr);
    struct Collect : btManifoldResult {
      using btManifoldResult::btManifoldResult;
      std::vector<std::pair<double, int>> points;  // distance, triangle
      void addContactPoint(const btVector3&, const btVector3&, btScalar depth) override { points.push_back({depth, m_index1}); }
    } collect(&a, &b);
    algorithm->processCollision(&a, &b, q.info, &collect);
    algorithm->~btCollisionAlgorithm();
    q.dispatcher.freeCollisionAlgorithm(algorithm);
    // the query, unmerged (max_points large, two-sided: as Bullet reports)
    std::vector<SphereContact> ours;
    QuerySphere(&q.dispatcher, q.info, q.object, c, r, gap, 100, &ours);
    // the deepest within the gap agree (Bullet also reports a little beyond it: its own threshold)
    double deepest = 1;
    for (const auto& [d, t] : collect.points) deepest = std::min(deepest, d + gap);
    if (!(deepest <= gap)) {
      EXPECT_TRUE(ours.empty()) << "trial " << trial;
      continue;
    }
    ASSERT_FALSE(ours.empty()) << "trial " << trial;
    EXPECT_NEAR(ours[0].distance, deepest, 1e-12) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

}  // namespace
}  // namespace capsim::tether
