// Paths on the barrier plane, arc-length parametrised.
//
// Line: r(s) = start + s d. Sine: r(u) = start + u d + A sin(k u) n with k = 2 pi / wavelength and
// n = z x d; |r'(u)| = sqrt(1 + (A k cos ku)^2), so s(u) = integral_0^u |r'| has no elementary form.
// The integrand has period pi / k (half a wavelength), so s(u) = m S_half + s_half(u - m pi/k); a
// table of s_half at 64 cell boundaries (5-point Gauss-Legendre per cell, exact to degree 9, error
// far below 1e-12 m) plus one Gauss-Legendre integral inside the cell gives s(u), and a safeguarded
// Newton iteration (ds/du = |r'| >= 1) inverts it. The heading is the unit tangent
// h = r'/|r'|; its rate is dh/dt = (ds/dt) kappa (z x h) with signed curvature
// kappa = y'' / (1 + y'^2)^(3/2), y = A sin(k u). A polyline is straight between waypoints; its
// heading angle turns linearly over corner_blend of arc length around each interior waypoint.
#include "controller/trajectory.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>

#include <Eigen/Geometry>

namespace capsim::controller {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A direction counts as horizontal when its z part is below this fraction of its length.
constexpr double kHorizontalTolerance = 1e-9;
// Waypoints share the barrier plane when their z agree to this, m.
constexpr double kPlaneTolerance = 1e-6;

const Eigen::Vector3d kNormal = Eigen::Vector3d::UnitZ();

bool IsPositiveFinite(double v) { return std::isfinite(v) && v > 0; }

// Empty when d is a usable horizontal direction, else the matching message.
const char* CheckDirection(const Eigen::Vector3d& d, const char* not_horizontal,
                           const char* not_finite) {
  if (!d.allFinite() || d.norm() == 0) return not_finite;
  if (std::abs(d.z()) > kHorizontalTolerance * d.norm()) return not_horizontal;
  return "";
}

std::unique_ptr<Trajectory> Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return nullptr;
}

class LineTrajectory final : public Trajectory {
 public:
  explicit LineTrajectory(const LineParams& p) : start_(p.start) {
    d_ = p.direction.normalized();
    n_ = kNormal.cross(d_);
    length_ = p.length;
    speed_ = p.speed;
    start_time_ = p.start_time;
  }
  TrajectorySample Sample(double t) const override {
    double s, s_dot;
    ArcLengthAt(t, &s, &s_dot);
    TrajectorySample out;
    out.p_des = start_ + s * d_;
    out.p_des_dot = s_dot * d_;
    out.h_des = d_;
    out.h_des_dot.setZero();
    out.s = s;
    out.finished = s >= length_;
    return out;
  }
  double LateralDeviation(const Eigen::Vector3d& p) const override {
    return (p - start_).dot(n_);
  }
  Eigen::Vector3d PathHeadingAt(const Eigen::Vector3d&) const override { return d_; }

 private:
  Eigen::Vector3d start_, d_, n_;
};

class SineTrajectory final : public Trajectory {
 public:
  explicit SineTrajectory(const SineParams& p)
      : start_(p.start), A_(p.amplitude), k_(2 * kPi / p.wavelength), U_(p.along_track_length) {
    d_ = p.direction.normalized();
    n_ = kNormal.cross(d_);
    half_period_ = kPi / k_;
    cell_ = half_period_ / kCells;
    table_[0] = 0;
    for (int j = 0; j < kCells; ++j) table_[j + 1] = table_[j] + Integrate(j * cell_, (j + 1) * cell_);
    half_arc_ = table_[kCells];
    speed_ = p.speed;
    start_time_ = p.start_time;
    length_ = ArcLength(U_);
  }

  TrajectorySample Sample(double t) const override {
    double s, s_dot;
    ArcLengthAt(t, &s, &s_dot);
    const double u = s >= length_ ? U_ : InverseArcLength(s);
    const double speed_u = SpeedAt(u);
    const double y1 = A_ * k_ * std::cos(k_ * u);
    const double y2 = -A_ * k_ * k_ * std::sin(k_ * u);
    const double kappa = y2 / (speed_u * speed_u * speed_u);
    TrajectorySample out;
    out.p_des = start_ + u * d_ + A_ * std::sin(k_ * u) * n_;
    out.h_des = (d_ + y1 * n_) / speed_u;
    out.p_des_dot = s_dot * out.h_des;
    out.h_des_dot = s_dot * kappa * kNormal.cross(out.h_des);
    out.s = s;
    out.finished = s >= length_;
    return out;
  }
  double LateralDeviation(const Eigen::Vector3d& p) const override {
    const double u = AlongTrack(p);
    return (p - start_).dot(n_) - A_ * std::sin(k_ * u);
  }
  Eigen::Vector3d PathHeadingAt(const Eigen::Vector3d& p) const override {
    const double u = AlongTrack(p);
    return (d_ + A_ * k_ * std::cos(k_ * u) * n_).normalized();
  }

 private:
  static constexpr int kCells = 64;

  double AlongTrack(const Eigen::Vector3d& p) const {
    return std::clamp((p - start_).dot(d_), 0.0, U_);
  }
  double SpeedAt(double u) const {
    const double y1 = A_ * k_ * std::cos(k_ * u);
    return std::sqrt(1 + y1 * y1);
  }
  // 5-point Gauss-Legendre of |r'| over [a, b].
  double Integrate(double a, double b) const {
    static constexpr std::array<double, 5> kX = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                                 0.5384693101056831, 0.9061798459386640};
    static constexpr std::array<double, 5> kW = {0.2369268850561891, 0.4786286704993665,
                                                 0.5688888888888889, 0.4786286704993665,
                                                 0.2369268850561891};
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    double sum = 0;
    for (int i = 0; i < 5; ++i) sum += kW[i] * SpeedAt(mid + half * kX[i]);
    return half * sum;
  }
  // s_half(r) for r in [0, half_period].
  double HalfArcLength(double r) const {
    const int j = std::clamp(static_cast<int>(r / cell_), 0, kCells - 1);
    return table_[j] + Integrate(j * cell_, r);
  }
  double ArcLength(double u) const {
    const double m = std::floor(u / half_period_);
    return m * half_arc_ + HalfArcLength(u - m * half_period_);
  }
  double InverseArcLength(double s) const {
    const double m = std::floor(s / half_arc_);
    const double target = s - m * half_arc_;
    // safeguarded Newton on the monotone s_half(r) - target over [0, half_period]
    double lo = 0, hi = half_period_;
    double r = target / half_arc_ * half_period_;
    for (int iter = 0; iter < 60; ++iter) {
      const double f = HalfArcLength(r) - target;
      if (f > 0) hi = r; else lo = r;
      double next = r - f / SpeedAt(r);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const double step = std::abs(next - r);
      r = next;
      if (step <= 1e-15 * half_period_) break;
    }
    return m * half_period_ + r;
  }

  Eigen::Vector3d start_, d_, n_;
  double A_, k_, U_;
  double half_period_ = 0, cell_ = 0, half_arc_ = 0;
  std::array<double, kCells + 1> table_{};
};

class PolylineTrajectory final : public Trajectory {
 public:
  explicit PolylineTrajectory(const PolylineParams& p)
      : points_(p.waypoints), blend_(p.corner_blend) {
    const int segments = static_cast<int>(points_.size()) - 1;
    cumulative_.assign(1, 0.0);
    for (int j = 0; j < segments; ++j) {
      const Eigen::Vector3d delta = points_[j + 1] - points_[j];
      directions_.push_back(delta.normalized());
      cumulative_.push_back(cumulative_.back() + delta.norm());
      double theta = std::atan2(delta.y(), delta.x());
      // unwrap so that each corner turns by at most pi
      if (j > 0) {
        while (theta - angles_.back() > kPi) theta -= 2 * kPi;
        while (theta - angles_.back() < -kPi) theta += 2 * kPi;
      }
      angles_.push_back(theta);
    }
    length_ = cumulative_.back();
    speed_ = p.speed;
    start_time_ = p.start_time;
  }

  TrajectorySample Sample(double t) const override {
    double s, s_dot;
    ArcLengthAt(t, &s, &s_dot);
    const int j = SegmentAt(s);
    double theta_rate;
    TrajectorySample out;
    out.p_des = points_[j] + (s - cumulative_[j]) * directions_[j];
    out.p_des_dot = s_dot * directions_[j];
    out.h_des = HeadingAt(s, j, &theta_rate);
    out.h_des_dot = s_dot * theta_rate * kNormal.cross(out.h_des);
    out.s = s;
    out.finished = s >= length_;
    return out;
  }
  double LateralDeviation(const Eigen::Vector3d& p) const override {
    double s = 0;
    int j = 0;
    Eigen::Vector3d closest = points_.front();
    Closest(p, &s, &j, &closest);
    Eigen::Vector3d offset = p - closest;
    offset.z() = 0;
    const double side = kNormal.cross(directions_[j]).dot(offset);
    return side < 0 ? -offset.norm() : offset.norm();
  }
  Eigen::Vector3d PathHeadingAt(const Eigen::Vector3d& p) const override {
    double s = 0, rate = 0;
    int j = 0;
    Eigen::Vector3d closest = points_.front();
    Closest(p, &s, &j, &closest);
    return HeadingAt(s, j, &rate);
  }

 private:
  int SegmentAt(double s) const {
    const int segments = static_cast<int>(directions_.size());
    const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
    const int j = static_cast<int>(it - cumulative_.begin()) - 1;
    return std::clamp(j, 0, segments - 1);
  }
  // heading at arc length s on segment j, and d(theta)/ds (1/m)
  Eigen::Vector3d HeadingAt(double s, int j, double* theta_rate) const {
    const int segments = static_cast<int>(directions_.size());
    double theta = angles_[j];
    *theta_rate = 0;
    if (blend_ > 0) {
      // corner i sits at cumulative_[i] between segments i-1 and i
      for (int i = j; i <= j + 1; ++i) {
        if (i < 1 || i > segments - 1) continue;
        const double from_start = s - (cumulative_[i] - 0.5 * blend_);
        if (from_start >= 0 && from_start <= blend_) {
          const double turn = angles_[i] - angles_[i - 1];
          theta = angles_[i - 1] + turn * from_start / blend_;
          *theta_rate = turn / blend_;
        }
      }
    }
    return Eigen::Vector3d(std::cos(theta), std::sin(theta), 0);
  }
  void Closest(const Eigen::Vector3d& p, double* s_best, int* j_best,
               Eigen::Vector3d* closest) const {
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < static_cast<int>(directions_.size()); ++j) {
      Eigen::Vector3d rel = p - points_[j];
      rel.z() = 0;
      const double seg = cumulative_[j + 1] - cumulative_[j];
      const double along = std::clamp(rel.dot(directions_[j]), 0.0, seg);
      const double dist = (rel - along * directions_[j]).norm();
      if (dist < best) {
        best = dist;
        *s_best = cumulative_[j] + along;
        *j_best = j;
        *closest = points_[j] + along * directions_[j];
      }
    }
  }

  std::vector<Eigen::Vector3d> points_;
  std::vector<Eigen::Vector3d> directions_;
  std::vector<double> cumulative_;
  std::vector<double> angles_;
  double blend_;
};

bool ParseNumber(const std::string& field, double* value) {
  const char* begin = field.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  if (*begin == '\0') return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
  if (*end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

}  // namespace

void Trajectory::ArcLengthAt(double t, double* s, double* s_dot) const {
  const double travelled = speed_ * (t - start_time_);
  if (!(travelled > 0)) {
    *s = 0;
    *s_dot = 0;
  } else if (travelled >= length_) {
    *s = length_;
    *s_dot = 0;
  } else {
    *s = travelled;
    *s_dot = speed_;
  }
}

double Trajectory::HeadingError(const Eigen::Vector3d& p, const Eigen::Vector3d& h) const {
  return AngleBetween(h, PathHeadingAt(p));
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

std::unique_ptr<Trajectory> MakeLineTrajectory(const LineParams& p, std::string* error) {
  if (!p.start.allFinite()) return Fail(error, "line.start: expected a finite point");
  const char* d = CheckDirection(p.direction, "line.direction: expected a horizontal vector "
                                 "(the path lies on the barrier plane)",
                                 "line.direction: expected a finite non-zero vector");
  if (*d) return Fail(error, d);
  if (!IsPositiveFinite(p.length)) return Fail(error, "line.length: expected a finite value > 0 m");
  if (!IsPositiveFinite(p.speed)) return Fail(error, "line.speed: expected a finite value > 0 m/s");
  if (!std::isfinite(p.start_time)) return Fail(error, "line.start_time: expected a finite time");
  return std::make_unique<LineTrajectory>(p);
}

std::unique_ptr<Trajectory> MakeSineTrajectory(const SineParams& p, std::string* error) {
  if (!p.start.allFinite()) return Fail(error, "sine.start: expected a finite point");
  const char* d = CheckDirection(p.direction, "sine.direction: expected a horizontal vector "
                                 "(the path lies on the barrier plane)",
                                 "sine.direction: expected a finite non-zero vector");
  if (*d) return Fail(error, d);
  if (!(std::isfinite(p.amplitude) && p.amplitude >= 0))
    return Fail(error, "sine.amplitude: expected a finite value >= 0 m");
  if (!IsPositiveFinite(p.wavelength))
    return Fail(error, "sine.wavelength: expected a finite value > 0 m");
  if (!IsPositiveFinite(p.along_track_length))
    return Fail(error, "sine.along_track_length: expected a finite value > 0 m");
  if (!IsPositiveFinite(p.speed)) return Fail(error, "sine.speed: expected a finite value > 0 m/s");
  if (!std::isfinite(p.start_time)) return Fail(error, "sine.start_time: expected a finite time");
  return std::make_unique<SineTrajectory>(p);
}

std::unique_ptr<Trajectory> MakePolylineTrajectory(const PolylineParams& p, std::string* error) {
  const int n = static_cast<int>(p.waypoints.size());
  if (n < 2) {
    return Fail(error, "polyline.waypoints: expected at least 2 points, got " + std::to_string(n));
  }
  double shortest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const std::string where = "polyline.waypoints[" + std::to_string(i) + "]: ";
    if (!p.waypoints[i].allFinite()) return Fail(error, where + "expected a finite point");
    if (std::abs(p.waypoints[i].z() - p.waypoints[0].z()) > kPlaneTolerance)
      return Fail(error, where + "expected the same z as waypoint 0 (the path lies on the barrier "
                             "plane)");
    if (i > 0) {
      const double seg = (p.waypoints[i] - p.waypoints[i - 1]).norm();
      if (!(seg > 0)) return Fail(error, where + "coincides with the previous waypoint");
      shortest = std::min(shortest, seg);
    }
  }
  if (!IsPositiveFinite(p.speed))
    return Fail(error, "polyline.speed: expected a finite value > 0 m/s");
  if (!std::isfinite(p.start_time))
    return Fail(error, "polyline.start_time: expected a finite time");
  if (!(std::isfinite(p.corner_blend) && p.corner_blend >= 0))
    return Fail(error, "polyline.corner_blend: expected a finite value >= 0 m");
  if (p.corner_blend > shortest)
    return Fail(error, "polyline.corner_blend: must not exceed the shortest segment (" +
                           std::to_string(shortest) + " m)");
  return std::make_unique<PolylineTrajectory>(p);
}

bool LoadWaypointsCsv(const std::string& path, double default_z,
                      std::vector<Eigen::Vector3d>* waypoints, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = path + ": cannot open file";
    return false;
  }
  std::vector<Eigen::Vector3d> points;
  std::string line;
  int line_number = 0;
  bool seen_content = false;
  while (std::getline(in, line)) {
    ++line_number;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> fields;
    size_t begin = 0;
    while (true) {
      const size_t comma = line.find(',', begin);
      fields.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos
                                                                     : comma - begin));
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
    double values[3] = {0, 0, default_z};
    const bool first_numeric = ParseNumber(fields[0], &values[0]);
    if (!seen_content && !first_numeric) {
      seen_content = true;  // a header line
      continue;
    }
    seen_content = true;
    bool ok = first_numeric && (fields.size() == 2 || fields.size() == 3);
    for (size_t i = 1; ok && i < fields.size(); ++i) ok = ParseNumber(fields[i], &values[i]);
    if (!ok) {
      if (error) {
        *error = path + ":" + std::to_string(line_number) +
                 ": expected 2 or 3 comma-separated numbers (x, y[, z] in m), got '" +
                 line.substr(first) + "'";
      }
      return false;
    }
    points.emplace_back(values[0], values[1], values[2]);
  }
  if (points.size() < 2) {
    if (error) *error = path + ": expected at least 2 waypoints, got " + std::to_string(points.size());
    return false;
  }
  *waypoints = std::move(points);
  return true;
}

}  // namespace capsim::controller
