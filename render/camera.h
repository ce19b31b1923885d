#pragma once
// A pinhole camera placed by position and target (as in a scene file), and the projection of world
// points to pixels that tests use to check where things were drawn.
//
// Camera frame S follows Drake's (and OpenCV's) convention: So at the eye, Sz along the view
// direction, Sx to the right of the image, Sy down the image. Pixel coordinates (u, v) run from the
// top-left corner of the image, so pixel (i, j) covers [i, i+1) x [j, j+1) and its centre is at
// (i + 0.5, j + 0.5). With f = (height / 2) / tan(fov / 2):
//   u = width / 2 + f x_S / z_S,   v = height / 2 + f y_S / z_S.
// The OpenGL matrices below reproduce exactly this mapping (tests/render/camera_test.cc checks it
// against rendered pixels).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

namespace capsim::render {

struct Camera {
  Eigen::Vector3d position{0.8, -0.8, 0.6};          // p_WSo, eye position in world, m
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // world point at the image centre, m
  Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();   // world direction that points up in the image
  double fov_deg = 45.0;                             // vertical field of view, degrees, in (0, 170]
  double near = 0.01;                                // near clip distance, m, > 0
  double far = 50.0;                                 // far clip distance, m, > near
};

// Throws RenderError naming `what` (e.g. "scene.yaml: render.camera") if the eye coincides with the
// target, up_W is (nearly) parallel to the view direction, the field of view is outside (0, 170]
// degrees, the clip distances are not 0 < near < far, or any number is not finite.
void ValidateCamera(const Camera& camera, const std::string& what);

// Pose of the camera frame S in world (Sz toward the target, Sx right, Sy down). Camera must be
// valid.
Eigen::Isometry3d CalcX_WS(const Camera& camera);

// Focal length in pixels for an image `height` pixels tall: (height / 2) / tan(fov / 2).
double CalcFocalLengthPixels(const Camera& camera, int height);

// Pixel coordinates (u right, v down, from the top-left corner; see above) of world point Q, or
// nullopt if Q is not in front of the near plane.
std::optional<Eigen::Vector2d> ProjectToPixel(const Camera& camera, int width, int height,
                                              const Eigen::Vector3d& p_WQ);

// The world point at depth z_S (m, along Sz) seen through pixel coordinates (u, v): the inverse of
// ProjectToPixel for points in front of the camera.
Eigen::Vector3d UnprojectPixel(const Camera& camera, int width, int height,
                               const Eigen::Vector2d& uv, double z_S);

// OpenGL modelview of the camera (world -> GL eye coordinates: x right, y up, looking along -z).
Eigen::Matrix4d CalcGlViewMatrix(const Camera& camera);
// OpenGL perspective projection (gluPerspective) for width/height aspect.
Eigen::Matrix4d CalcGlProjectionMatrix(const Camera& camera, int width, int height);

// Default views. Angles in radians: azimuth about Wz from +Wx, elevation above the Wx-Wy plane.
// The overview frames the whole `bounds_W` box (its bounding sphere fits the vertical and
// horizontal field of view); the follow camera looks at `target_W` from `distance` metres.
Camera MakeOverviewCamera(const Eigen::AlignedBox3d& bounds_W, double azimuth = -1.0,
                          double elevation = 0.6, double fov_deg = 45.0);
Camera MakeFollowCamera(const Eigen::Vector3d& target_W, double distance, double azimuth = -1.0,
                        double elevation = 0.8, double fov_deg = 45.0);

}  // namespace capsim::render
