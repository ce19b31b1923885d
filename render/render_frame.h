#pragma once
// What one video frame shows, as plain data: sim/ fills it from the world state each frame and
// render/ draws it. No Bullet here; poses are X_WG (geometry frame G in world W), SI units.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace capsim::render {

// Colour with components in [0, 1] (sRGB, no gamma handling: what you give is what is lit).
struct Color {
  float r = 0.7f;
  float g = 0.7f;
  float b = 0.7f;
};

// The shape of one drawable. Primitives are centred on Go; cylinders and capsules run along Gz,
// as URDF cylinders and Bullet's btCapsuleShapeZ do.
struct Geometry {
  enum class Kind { kMesh, kBox, kSphere, kCylinder, kCapsule };
  Kind kind = Kind::kBox;
  std::string mesh;                                 // kMesh: mesh id = file path given to MeshCache
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  // kMesh: per-axis scale (URDF <mesh scale>), 1
  Eigen::Vector3d size = Eigen::Vector3d::Ones();   // kBox: full extents along Gx, Gy, Gz, m
  double radius = 0.01;                             // kSphere, kCylinder, kCapsule: m
  double length = 0.02;                             // kCylinder: full length; kCapsule: length
                                                    // including both rounded ends (>= 2 radius), m
};

struct DrawItem {
  Geometry geometry;
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();  // pose of the geometry in world
  Color color;
  // true: triangles facing away from the camera (counter-clockwise winding seen from behind) are
  // not drawn. A lumen's triangles face its axis, so its near wall is open to the camera and the
  // capsule inside shows through it (a cut-away view); a closed mesh looks the same either way.
  bool cull_back_faces = false;
};

// A line through world points, drawn unlit on top of the shaded scene but depth-tested against it.
struct Polyline {
  std::vector<Eigen::Vector3d> points_W;  // m, in drawing order
  Color color{1.0f, 1.0f, 0.0f};
  float width = 2.0f;  // pixels
};

// A shaded arrow from `p_WO` along `direction_W` (normalised when drawn): the EPM magnetization
// axis.
struct Arrow {
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();          // tail, m
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitZ();  // any nonzero length
  double length = 0.1;                                     // tail to tip, m
  double shaft_radius = 0.003;                             // m; the head is 2.5x wider
  Color color{1.0f, 0.3f, 0.1f};
};

struct RenderFrame {
  std::vector<DrawItem> items;
  std::vector<Polyline> polylines;  // e.g. the desired path and the capsule's trace so far
  std::vector<Arrow> arrows;        // e.g. the EPM magnetization axis
  std::string text;  // one line drawn at the top left (bitmap font), e.g. time and errors
};

}  // namespace capsim::render
