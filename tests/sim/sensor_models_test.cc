// Sensor models of the sensors mode: the Hall triplet's noise-free reading is the exact field plus
// the capsule magnet's own, its noise, bias, quantization and saturation behave as specified; the
// IMU at rest reads +g upward with its bias, its gyro bias walks with the specified density; the
// scene's sensors and the scene's estimator agree (noise-free: the pose back to ~1e-9 m); the
// scene section loads with its defaults and rejects bad input naming the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "controller/capsule_estimator.h"
#include "magnetics/cylinder_field.h"
#include "sim/gaussian_noise.h"
#include "sim/hall_sensor.h"
#include "sim/imu_sensor.h"
#include "scene/scene_control_node.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"

namespace capsim::sim {
namespace {

using ::testing::HasSubstr;

const std::string kLine = std::string(CAPSIM_SOURCE_DIR) + "/scenes/line.yaml";

// The scenes' EPM: centre `height` above p, magnetized along -Wx (Ez), Ex pointing down.
Eigen::Isometry3d EpmAbove(const Eigen::Vector3d& p, double height) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d ex(0, 0, -1), ez(-1, 0, 0);
  X.linear() << ex, ez.cross(ex), ez;
  X.translation() = p + Eigen::Vector3d(0, 0, height);
  return X;
}

Eigen::Isometry3d CapsuleAt(const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X.translation() = p;
  return X;
}

HallSpec Quiet() {
  HallSpec s;
  s.noise = s.bias = s.resolution = 0;
  return s;
}

TEST(HallSensor, NoiseFreeReadingIsTheExactFieldPlusTheCapsuleMagnets) {
  const HallSpec spec = Quiet();
  HallTripletSpec t;
  t.position = Eigen::Vector3d(0.008, 0, 0.006);
  t.rpy = Eigen::Vector3d(0.1, -0.2, 0.3);
  HallSensor hall(t, spec, magnetics::kPaperCapsule, Eigen::Vector3d::Zero(), 1);
  const Eigen::Isometry3d X_WC = CapsuleAt(Eigen::Vector3d(0.4, 0.01, 0.02));
  const Eigen::Isometry3d X_WE = EpmAbove(Eigen::Vector3d(0.4, 0, 0.02), 0.1);
  const Eigen::Vector3d p_WH = X_WC * t.position;
  const Eigen::Vector3d B_W =
      X_WE.linear() * magnetics::CalcCylinderField(magnetics::kPaperEpm, X_WE.inverse() * p_WH);
  const Eigen::Vector3d own = magnetics::CalcCylinderField(magnetics::kPaperCapsule, t.position);
  const HallReading r = hall.Sample(magnetics::kPaperEpm, X_WE, X_WC);
  const Eigen::Vector3d expected = hall.R_CH().transpose() * (X_WC.linear().transpose() * B_W + own);
  EXPECT_LT((r.B_H - expected).norm(), 1e-15);
  EXPECT_FALSE(r.saturated);
  // the mounting round trip: R_CH from rpy is a rotation
  EXPECT_LT((hall.R_CH().transpose() * hall.R_CH() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

// 20000 samples: the sample mean is within 4 sigma/sqrt(n) of truth + bias, the sample std within
// 3 % of the noise (std of a std estimate ~ 1/sqrt(2n) = 0.5 %).
TEST(HallSensor, NoiseAndBiasHaveTheSpecifiedMoments) {
  HallSpec spec = Quiet();
  spec.noise = 1e-4;
  spec.bias = 5e-5;
  HallTripletSpec t;  // at (0, 0, 0), 10 mm beside the magnet (offset along -Cx): ~0.1 T
  const Eigen::Vector3d p_CCm(-0.010, 0, 0);
  HallSensor hall(t, spec, magnetics::kPaperCapsule, p_CCm, 3);
  HallSensor quiet(t, Quiet(), magnetics::kPaperCapsule, p_CCm, 3);
  const Eigen::Isometry3d X_WC = CapsuleAt(Eigen::Vector3d(0.4, 0, 0.02));
  const Eigen::Isometry3d X_WE = EpmAbove(Eigen::Vector3d(0.4, 0, 0.02), 0.1);
  const Eigen::Vector3d truth = quiet.Sample(magnetics::kPaperEpm, X_WE, X_WC).B_H;
  const int n = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = hall.Sample(magnetics::kPaperEpm, X_WE, X_WC).B_H - truth;
    sum += d;
    sq += d.cwiseProduct(d);
  }
  const Eigen::Vector3d mean = sum / n;
  ASSERT_LT(truth.cwiseAbs().maxCoeff(), spec.range);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mean[i], hall.bias_H()[i], 4 * spec.noise / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sq[i] / n - mean[i] * mean[i]), spec.noise, 0.03 * spec.noise);
  }
  EXPECT_GT(hall.bias_H().norm(), 0);
}

TEST(HallSensor, QuantizesToItsResolutionAndSaturatesAtItsRange) {
  HallSpec spec = Quiet();
  spec.resolution = 1e-3;
  HallTripletSpec t;
  t.position = Eigen::Vector3d(0.008, 0, 0.006);
  HallSensor hall(t, spec, magnetics::kPaperCapsule, Eigen::Vector3d::Zero(), 1);
  const Eigen::Isometry3d X_WC = CapsuleAt(Eigen::Vector3d(0.4, 0, 0.02));
  const HallReading r = hall.Sample(magnetics::kPaperEpm, EpmAbove(X_WC.translation(), 0.1), X_WC);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.B_H[i] / 1e-3, std::round(r.B_H[i] / 1e-3), 1e-9);
  // the capsule magnet alone gives ~0.19 T along Hx here: a 0.15 T range clips it
  spec.range = 0.15;
  HallSensor small(t, spec, magnetics::kPaperCapsule, Eigen::Vector3d::Zero(), 1);
  const HallReading s = small.Sample(magnetics::kPaperEpm, EpmAbove(X_WC.translation(), 0.1), X_WC);
  EXPECT_TRUE(s.saturated);
  EXPECT_EQ(s.B_H.cwiseAbs().maxCoeff(), 0.15);
}

// At rest the accelerometer reads the specific force -g (up) in its axes plus its bias, the gyro
// its bias; the gyro bias performs a random walk whose variance after T is walk^2 T: over 400
// independent IMUs the sample variance after 100 s is within 25 % of it (std of a variance
// estimate ~ sqrt(2/400) = 7 %).
TEST(ImuSensor, AtRestReadsGravityUpAndItsBiasesAndTheBiasWalks) {
  ImuSpec spec;
  spec.rpy = Eigen::Vector3d(0.2, 0.1, -0.4);
  spec.accel_noise = spec.gyro_noise = 0;
  spec.gyro_bias_walk = 0;
  const Eigen::Vector3d g(0, 0, -9.81);
  ImuSensor imu(spec, g, 5);
  const Eigen::Isometry3d X_WC = CapsuleAt(Eigen::Vector3d(0.4, 0, 0.02));
  const Eigen::Matrix3d R_WI =
      X_WC.linear() * PoseSpec{Eigen::Vector3d::Zero(), spec.rpy}.ToIsometry().linear();
  for (int i = 0; i < 3; ++i) {
    const ImuReading r = imu.Sample(0.01 * i, X_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    EXPECT_LT((r.accel_I - (R_WI.transpose() * -g + imu.accel_bias_I())).norm(), 1e-12);
    EXPECT_LT((r.gyro_I - imu.gyro_bias_I()).norm(), 1e-15);
  }
  // a capsule turning at a constant rate w_W: the gyro reads that rate in its own axes (the
  // rotation over the 10 ms period is exp(w T), so its log / T is w to rounding: 1e-12)
  const Eigen::Vector3d w_W(0.1, -0.3, 0.2);
  Eigen::Isometry3d X_turned = X_WC;
  X_turned.linear() = Eigen::AngleAxisd(w_W.norm() * 0.01, w_W.normalized()) * X_WC.linear();
  const ImuReading r = imu.Sample(0.03, X_turned, Eigen::Vector3d::Zero(), w_W);
  EXPECT_LT((r.gyro_I - (R_WI.transpose() * w_W + imu.gyro_bias_I())).norm(), 1e-12);

  spec.gyro_bias = 0;
  spec.gyro_bias_walk = 1e-4;
  double var = 0;
  const int imus = 400;
  for (int k = 0; k < imus; ++k) {
    ImuSensor walker(spec, g, DeriveSeed(9, k));
    for (int i = 0; i <= 1000; ++i)
      walker.Sample(0.1 * i, X_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    var += walker.gyro_bias_I().squaredNorm() / 3 / imus;
  }
  EXPECT_NEAR(var, 1e-8 * 100, 0.25 * 1e-8 * 100);
}

// The IMU's accelerometer differentiates its own point's velocity over the sample period: a
// capsule accelerating uniformly at a reads a - g.
TEST(ImuSensor, ReadsTheMeanAccelerationOverItsPeriod) {
  ImuSpec spec;
  spec.accel_noise = spec.gyro_noise = spec.accel_bias = spec.gyro_bias = spec.gyro_bias_walk = 0;
  const Eigen::Vector3d g(0, 0, -9.81), a(0.3, -0.2, 0.1);
  ImuSensor imu(spec, g, 1);
  const Eigen::Isometry3d X_WC = CapsuleAt(Eigen::Vector3d(0.4, 0, 0.02));
  imu.Sample(0.0, X_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const ImuReading r = imu.Sample(0.01, X_WC, a * 0.01, Eigen::Vector3d::Zero());
  EXPECT_LT((X_WC.linear() * r.accel_I - (a - g)).norm(), 1e-12);
}

// The gyro reads the mean rate over its period, not the rate at the sample instant: a capsule
// that turns in short spikes (as a capsule sticking and slipping on the plate does: 20 rad/s for
// 2 ms, then still) and is sampled at 100 Hz; integrating the samples (q <- q exp(w T), what the
// orientation filter does) gives back the true orientation to rounding (1e-12 rad after 50
// samples), while the instantaneous rate at a sample inside a spike would count it 5 times over.
TEST(ImuSensor, GyroReadsTheMeanRateOverItsPeriod) {
  ImuSpec spec;
  spec.accel_noise = spec.gyro_noise = spec.accel_bias = spec.gyro_bias = spec.gyro_bias_walk = 0;
  spec.rpy = Eigen::Vector3d(0.3, -0.2, 0.5);
  ImuSensor imu(spec, Eigen::Vector3d(0, 0, -9.81), 2);
  const Eigen::Matrix3d R_CI = PoseSpec{Eigen::Vector3d::Zero(), spec.rpy}.ToIsometry().linear();
  Eigen::Isometry3d X_WC = CapsuleAt(Eigen::Vector3d(0.4, 0, 0.02));
  Eigen::Matrix3d R_WI_integrated = X_WC.linear() * R_CI;
  const double dt = 0.001, T = 0.01;
  int samples = 0;
  double spike_rate_at_sample = 0;
  for (int step = 0; step <= 500; ++step) {
    // 20 rad/s about a tilted axis during steps 7-8 of every 10 (a sample falls at step 10k)
    const bool spiking = step % 10 == 7 || step % 10 == 8 || step % 10 == 0;
    const Eigen::Vector3d w_W = spiking ? Eigen::Vector3d(3, 20, -4) : Eigen::Vector3d::Zero();
    if (step % 10 == 0) {
      const ImuReading r = imu.Sample(step * dt, X_WC, Eigen::Vector3d::Zero(), w_W);
      if (step > 0) {
        R_WI_integrated = R_WI_integrated * Eigen::AngleAxisd(r.gyro_I.norm() * T, r.gyro_I.normalized());
        spike_rate_at_sample = std::max(spike_rate_at_sample, w_W.norm());
        ++samples;
      }
    }
    if (step == 500) break;  // the last sample closes the last period
    X_WC.linear() = Eigen::AngleAxisd(w_W.norm() * dt, w_W.normalized()) * X_WC.linear();
  }
  ASSERT_EQ(samples, 50);
  ASSERT_GT(spike_rate_at_sample, 20);  // the instants sampled were inside spikes
  const Eigen::AngleAxisd off((X_WC.linear() * R_CI).transpose() * R_WI_integrated);
  EXPECT_LT(std::abs(off.angle()), 1e-12);
}

// The scene's sensors (noise-free) through the scene's estimator: the sim models and the
// estimator's calibration agree to rounding.
TEST(SceneSensors, NoiseFreeSceneSensorsGiveThePoseBack) {
  Scene scene = LoadScene(kLine, {"localization.mode=sensors", "localization.sensors.hall.noise=0",
                                  "localization.sensors.hall.bias=0",
                                  "localization.sensors.hall.resolution=0",
                                  "localization.sensors.imu.accel_noise=0",
                                  "localization.sensors.imu.accel_bias=0",
                                  "localization.sensors.imu.gyro_noise=0",
                                  "localization.sensors.imu.gyro_bias=0",
                                  "localization.sensors.imu.gyro_bias_walk=0"});
  const SensorsSpec& s = scene.localization.sensors;
  controller::CapsuleEstimator est(MakeSceneEstimatorParams(scene));
  ASSERT_TRUE(est.ok()) << est.error();
  HallSensor h0(s.hall.triplet[0], s.hall, scene.capsule.magnet, scene.capsule.magnet_offset, 1);
  HallSensor h1(s.hall.triplet[1], s.hall, scene.capsule.magnet, scene.capsule.magnet_offset, 2);
  ImuSensor imu(s.imu, scene.physics.gravity, 3);
  const Eigen::Isometry3d X_WC = scene.capsule.initial.ToIsometry();
  Eigen::Isometry3d X_WE = EpmAbove(X_WC.translation(), 0.1);
  X_WE.translation() += Eigen::Vector3d(0.004, -0.003, 0);
  controller::CapsuleEstimate e;
  for (int i = 0; i < 20; ++i) {
    controller::SensorFrame f;
    f.time = 0.01 * i;
    f.B_Hk[0] = h0.Sample(scene.epm, X_WE, X_WC).B_H;
    f.B_Hk[1] = h1.Sample(scene.epm, X_WE, X_WC).B_H;
    const ImuReading r = imu.Sample(f.time, X_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    f.accel_I = r.accel_I;
    f.gyro_I = r.gyro_I;
    e = est.Step(f, X_WE);
  }
  ASSERT_EQ(e.status, controller::EstimatorStatus::kOk) << e.message;
  EXPECT_LT((e.pose.p_c - X_WC * scene.capsule.magnet_offset).norm(), 1e-9);
  EXPECT_LT((e.pose.h_c - X_WC.linear().col(2)).norm(), 1e-9);
}

TEST(SceneSensors, SectionDefaultsAndErrorsNameFileAndField) {
  const Scene scene = LoadScene(kLine, {"localization.mode=sensors"});
  EXPECT_EQ(scene.localization.mode, "sensors");
  EXPECT_EQ(scene.localization.sensors.method, "dipole-inversion");
  EXPECT_EQ(scene.localization.sensors.hall.range, 0.266);
  auto error = [](const std::vector<std::string>& sets) {
    try {
      LoadScene(kLine, sets);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(error({"localization.sensors.hall.range=0"}),
              HasSubstr("line.yaml"));
  EXPECT_THAT(error({"localization.sensors.hall.range=0"}),
              HasSubstr("localization.sensors.hall.range: expected"));
  EXPECT_THAT(error({"localization.sensors.hall.triplets=[{position: [0.03, 0, 0]}, {}]"}),
              HasSubstr("localization.sensors.hall.triplets[0].position"));
  EXPECT_THAT(error({"localization.sensors.hall.triplets=[{position: [0, 0, 0]}, "
                     "{position: [0, 0, 0]}]"}),
              HasSubstr("at least 0.1 mm apart"));
  EXPECT_THAT(error({"localization.sensors.filter.k_p=0"}),
              HasSubstr("localization.sensors.filter.k_p"));
}

}  // namespace
}  // namespace capsim::sim
