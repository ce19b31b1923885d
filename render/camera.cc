#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "render/render_error.h"

namespace capsim::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

double DegToRad(double deg) { return deg * kPi / 180.0; }

Eigen::Vector3d DirectionFromAngles(double azimuth, double elevation) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
          std::sin(elevation)};
}

}  // namespace

void ValidateCamera(const Camera& camera, const std::string& what) {
  auto fail = [&](const std::string& why) { throw RenderError(what + ": " + why); };
  if (!camera.position.allFinite() || !camera.target.allFinite() || !camera.up_W.allFinite() ||
      !std::isfinite(camera.fov_deg) || !std::isfinite(camera.near) || !std::isfinite(camera.far)) {
    fail("expected finite numbers for position, target, up, fov_deg, near and far");
  }
  const Eigen::Vector3d view = camera.target - camera.position;
  if (view.norm() < 1e-9) fail("expected a target distinct from the camera position");
  if (camera.up_W.norm() < 1e-12) fail("expected a nonzero up vector");
  // up within ~0.06 degrees of the view direction leaves the image roll undefined
  if (view.normalized().cross(camera.up_W.normalized()).norm() < 1e-3) {
    fail("expected an up vector not parallel to the view direction");
  }
  if (!(camera.fov_deg > 0.0 && camera.fov_deg <= 170.0)) {
    std::ostringstream s;
    s << "fov_deg: expected a vertical field of view in (0, 170] degrees, got " << camera.fov_deg;
    fail(s.str());
  }
  if (!(camera.near > 0.0 && camera.far > camera.near)) {
    std::ostringstream s;
    s << "expected clip distances 0 < near < far, got near " << camera.near << " m, far "
      << camera.far << " m";
    fail(s.str());
  }
}

Eigen::Isometry3d CalcX_WS(const Camera& camera) {
  const Eigen::Vector3d Sz_W = (camera.target - camera.position).normalized();
  // image up is -Sy, so Sy points along -up projected off the view direction
  const Eigen::Vector3d Sx_W = Sz_W.cross(camera.up_W).normalized();
  const Eigen::Vector3d Sy_W = Sz_W.cross(Sx_W);
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear().col(0) = Sx_W;
  X_WS.linear().col(1) = Sy_W;
  X_WS.linear().col(2) = Sz_W;
  X_WS.translation() = camera.position;
  return X_WS;
}

double CalcFocalLengthPixels(const Camera& camera, int height) {
  return 0.5 * height / std::tan(0.5 * DegToRad(camera.fov_deg));
}

std::optional<Eigen::Vector2d> ProjectToPixel(const Camera& camera, int width, int height,
                                              const Eigen::Vector3d& p_WQ) {
  const Eigen::Vector3d p_SQ = CalcX_WS(camera).inverse() * p_WQ;
  if (p_SQ.z() < camera.near) return std::nullopt;
  const double f = CalcFocalLengthPixels(camera, height);
  return Eigen::Vector2d(0.5 * width + f * p_SQ.x() / p_SQ.z(),
                         0.5 * height + f * p_SQ.y() / p_SQ.z());
}

Eigen::Vector3d UnprojectPixel(const Camera& camera, int width, int height,
                               const Eigen::Vector2d& uv, double z_S) {
  const double f = CalcFocalLengthPixels(camera, height);
  const Eigen::Vector3d p_SQ((uv.x() - 0.5 * width) * z_S / f, (uv.y() - 0.5 * height) * z_S / f,
                             z_S);
  return CalcX_WS(camera) * p_SQ;
}

Eigen::Matrix4d CalcGlViewMatrix(const Camera& camera) {
  // GL eye axes are (Sx, -Sy, -Sz): flip y and z of S.
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = -1.0;
  flip(2, 2) = -1.0;
  return flip * CalcX_WS(camera).inverse().matrix();
}

Eigen::Matrix4d CalcGlProjectionMatrix(const Camera& camera, int width, int height) {
  const double aspect = static_cast<double>(width) / height;
  const double f = 1.0 / std::tan(0.5 * DegToRad(camera.fov_deg));
  const double n = camera.near;
  const double fa = camera.far;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (fa + n) / (n - fa);
  p(2, 3) = 2.0 * fa * n / (n - fa);
  p(3, 2) = -1.0;
  return p;
}

Camera MakeOverviewCamera(const Eigen::AlignedBox3d& bounds_W, double azimuth, double elevation,
                          double fov_deg) {
  Camera camera;
  camera.fov_deg = fov_deg;
  camera.target = bounds_W.center();
  const double radius = std::max(0.5 * bounds_W.diagonal().norm(), 1e-3);
  // the sphere fits the vertical field of view; 1.1 leaves a margin (wider images fit already)
  const double distance = 1.1 * radius / std::sin(0.5 * DegToRad(fov_deg));
  camera.position = camera.target + distance * DirectionFromAngles(azimuth, elevation);
  camera.near = std::max(1e-3, 0.01 * distance);
  camera.far = 10.0 * distance;
  return camera;
}

Camera MakeFollowCamera(const Eigen::Vector3d& target_W, double distance, double azimuth,
                        double elevation, double fov_deg) {
  Camera camera;
  camera.fov_deg = fov_deg;
  camera.target = target_W;
  camera.position = target_W + distance * DirectionFromAngles(azimuth, elevation);
  camera.near = std::max(1e-3, 0.01 * distance);
  camera.far = std::max(50.0, 100.0 * distance);
  return camera;
}

}  // namespace capsim::render
