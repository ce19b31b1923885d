// The URDF chain loader: urdf/rv6sdl.urdf against docs/robot.md's DH table (controller/dh_table.h,
// an independent description of the same arm), frame round trips of the loaded links, and every
// kind of bad URDF rejected with a message naming the file, the line, the element and what was
// expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "controller/dh_table.h"
#include "controller/kinematic_chain.h"
#include "scene/urdf_chain_loader.h"
#include "tests/controller/controller_test_util.h"

namespace capsim::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::ContainsRegex;
using ::testing::HasSubstr;

const std::string kArmUrdf = std::string(CAPSIM_SOURCE_DIR) + "/urdf/rv6sdl.urdf";

// FK: a product of ~12 rigid transforms of size ~1 m, roundoff ~1e-15; the URDF stores the joint
// origins with 17 significant digits and urdfdom turns rpy into a quaternion (another ~1e-16).
// 1e-9 m and rad are the required accuracy; a wrong origin or offset shows at >= 1e-3.
constexpr double kFkTolerance = 1e-9;

using controller::test::AngleBetween;
using controller::test::RandomQ;

TEST(ChainLoader, Rv6sdlHasTheJointsLimitsAndSpeedsOfRobotMd) {
  const UrdfArm arm = LoadUrdfArm(kArmUrdf);
  const std::vector<controller::DhRow> dh = controller::Rv6sdlDhTable();
  ASSERT_EQ(arm.chain.dof(), 6);
  for (int i = 0; i < 6; ++i) {
    const controller::RevoluteJoint& j = arm.chain.joints[i];
    EXPECT_EQ(j.name, "joint" + std::to_string(i + 1));
    // the URDF prints the radians with 17 digits: equal to the table's to the last bit or two
    EXPECT_NEAR(j.lower, dh[i].lower, 1e-15);
    EXPECT_NEAR(j.upper, dh[i].upper, 1e-15);
    EXPECT_NEAR(j.max_velocity, dh[i].max_velocity, 1e-14);
    EXPECT_NEAR(j.axis_J.norm(), 1.0, 1e-15);
  }
  EXPECT_TRUE(arm.chain.X_WA.isApprox(Eigen::Isometry3d::Identity(), 0));
  EXPECT_TRUE(arm.ignored_links.empty());
}

TEST(ChainLoader, Rv6sdlFkMatchesDhTableAt1000RandomConfigurations) {
  const UrdfArm arm = LoadUrdfArm(kArmUrdf);
  const std::vector<controller::DhRow> dh = controller::Rv6sdlDhTable();
  std::mt19937_64 rng(11);
  double worst_p = 0, worst_r = 0;
  for (int s = 0; s < 1000; ++s) {
    const Eigen::VectorXd q = RandomQ(arm.chain, rng);
    const std::vector<Eigen::Isometry3d> X_AF = controller::CalcDhFramePoses(dh, q);
    const Eigen::Isometry3d X_AT = controller::CalcFlangePose(arm.chain, q);
    worst_p = std::max(worst_p, (X_AT.translation() - X_AF[5].translation()).norm());
    worst_r = std::max(worst_r, AngleBetween(X_AT.linear(), X_AF[5].linear()));
    // every link frame: DH frame i-1 turned by q_i + offset_i (scripts/make_urdf.py)
    const std::vector<Eigen::Isometry3d> X_AL = controller::CalcLinkPoses(arm.chain, q);
    for (int i = 0; i < 6; ++i) {
      const Eigen::Isometry3d X_AFprev = i == 0 ? Eigen::Isometry3d::Identity() : X_AF[i - 1];
      const Eigen::Isometry3d expected =
          X_AFprev * Eigen::AngleAxisd(q[i] + dh[i].theta_offset, Eigen::Vector3d::UnitZ());
      worst_p = std::max(worst_p, (X_AL[i].translation() - expected.translation()).norm());
      worst_r = std::max(worst_r, AngleBetween(X_AL[i].linear(), expected.linear()));
    }
    // EPM centre on the default mount
    const Eigen::Isometry3d X_AE = controller::CalcEpmPose(arm.chain, q);
    const Eigen::Isometry3d expected_E = X_AF[5] * controller::DefaultEpmMount();
    worst_p = std::max(worst_p, (X_AE.translation() - expected_E.translation()).norm());
    worst_r = std::max(worst_r, AngleBetween(X_AE.linear(), expected_E.linear()));
  }
  EXPECT_LT(worst_p, kFkTolerance);
  EXPECT_LT(worst_r, kFkTolerance);
}

// The paper's set-up: magnetization perpendicular to the flange axis, the magnet (R 0.0508 m) clear
// of the flange face.
TEST(ChainLoader, DefaultEpmMountIsPerpendicularToTheFlangeAxisAndClearOfIt) {
  const UrdfArm arm = LoadUrdfArm(kArmUrdf);
  const Eigen::Isometry3d& X_TE = arm.chain.X_TE;
  EXPECT_NEAR(X_TE.linear().col(2).dot(Eigen::Vector3d::UnitZ()), 0.0, 1e-15);
  EXPECT_NEAR(X_TE.translation().head<2>().norm(), 0.0, 1e-15);
  EXPECT_GT(X_TE.translation().z(), 0.0508 + 0.02);
  EXPECT_LT(X_TE.translation().z(), 0.0508 + 0.05);
}

TEST(ChainLoader, Rv6sdlWristCentreAtZeroMatchesRobotMd) {
  const UrdfArm arm = LoadUrdfArm(kArmUrdf);
  // docs/robot.md quotes (-0.015, 0, 1.155) m to 1 mm
  const Eigen::Vector3d p =
      controller::CalcLinkPoses(arm.chain, Eigen::VectorXd::Zero(6))[4].translation();
  EXPECT_LT((p - Eigen::Vector3d(-0.015, 0, 1.155)).cwiseAbs().maxCoeff(), 5e-4);
}

// Links, masses and meshes: an arm of ~58 kg (docs/robot.md) plus the ~6.2 kg magnet on its
// adapter; every mesh resolved to an absolute existing file with the millimetre scale the URDF
// declares.
TEST(ChainLoader, Rv6sdlLinksCarryMassesAndResolvedMeshes) {
  const UrdfArm arm = LoadUrdfArm(kArmUrdf);
  std::vector<std::string> names;
  double arm_mass = 0;
  for (const UrdfLink& link : arm.links) {
    names.push_back(link.name);
    ASSERT_TRUE(link.has_inertial) << link.name;
    EXPECT_GT(link.mass, 0);
    EXPECT_TRUE(link.I_Ccm.isApprox(link.I_Ccm.transpose()));
    if (link.name != "epm") arm_mass += link.mass;
    ASSERT_EQ(link.visuals.size(), 1u) << link.name;
    ASSERT_EQ(link.collisions.size(), 1u) << link.name;
    for (const UrdfGeometry& g : {link.visuals[0], link.collisions[0]}) {
      EXPECT_EQ(g.kind, UrdfGeometry::Kind::kMesh);
      EXPECT_TRUE(fs::path(g.mesh).is_absolute()) << g.mesh;
      EXPECT_TRUE(fs::is_regular_file(g.mesh)) << g.mesh;
      EXPECT_TRUE(g.scale.isApprox(Eigen::Vector3d::Constant(0.001)));
    }
  }
  EXPECT_THAT(names, ::testing::ElementsAre("base_link", "link1", "link2", "link3", "link4",
                                            "link5", "link6", "flange", "epm"));
  EXPECT_NEAR(arm_mass, 58.0, 0.01);
  EXPECT_GT(arm.links.back().mass, 6.2);  // magnet 6.18 kg + adapter
  EXPECT_LT(arm.links.back().mass, 7.5);
  EXPECT_EQ(arm.links.back().mount, UrdfLink::Mount::kEpm);
  EXPECT_EQ(arm.links[7].mount, UrdfLink::Mount::kFlange);
  EXPECT_EQ(arm.links[0].body, -1);
  EXPECT_EQ(arm.links[6].body, 5);
}

// Mass properties of a closed triangle mesh of unit density, in its own frame (divergence theorem
// over origin-apex tetrahedra; Tonon 2004): V, first moment, and the second moment C = int r r^T
// dV.
struct MeshMass {
  double volume = 0;                                   // m^3
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   // about the centroid, per unit density, m^5
};

MeshMass MassOfObj(const std::string& path, const Eigen::Vector3d& scale) {
  std::ifstream in(path);
  std::vector<Eigen::Vector3d> v;
  std::string tag;
  double volume = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    ls >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      ls >> p.x() >> p.y() >> p.z();
      v.push_back(p.cwiseProduct(scale));
    } else if (tag == "f") {
      int idx[3];
      for (int& k : idx) {
        std::string word;
        ls >> word;
        k = std::stoi(word.substr(0, word.find('/'))) - 1;
      }
      const Eigen::Vector3d &a = v.at(idx[0]), &b = v.at(idx[1]), &c = v.at(idx[2]);
      const double vt = a.dot(b.cross(c)) / 6;  // signed: outward faces give a positive total
      volume += vt;
      first += vt * (a + b + c) / 4;
      const Eigen::Vector3d sum = a + b + c;
      C += vt / 20 *
           (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
    }
  }
  MeshMass m;
  m.volume = volume;
  m.centroid = first / volume;
  const Eigen::Matrix3d Cc = C - volume * m.centroid * m.centroid.transpose();
  m.inertia = Cc.trace() * Eigen::Matrix3d::Identity() - Cc;
  return m;
}

// The URDF's masses and inertias are those of the drawn solids (scripts/make_urdf.py integrates the
// exact cylinders and boxes; here the meshes, independently): one effective density over the arm,
// the COM and inertia of each link's mesh. The meshes' 48-gons hold 0.29% less area than the
// circles, so densities agree to 0.3% and inertias to ~0.6% (r^4 terms): 1% and 1.5% tolerances;
// COMs to 1 mm.
TEST(ChainLoader, Rv6sdlInertialsAreThoseOfTheDrawnMeshes) {
  const UrdfArm arm = LoadUrdfArm(kArmUrdf);
  std::vector<double> density;
  for (const UrdfLink& link : arm.links) {
    if (link.name == "epm") continue;  // two materials; its mass is checked above
    const UrdfGeometry& g = link.visuals.at(0);
    const MeshMass m = MassOfObj(g.mesh, g.scale);
    ASSERT_GT(m.volume, 0) << link.name << ": mesh not closed or faces inward";
    density.push_back(link.mass / m.volume);
    const Eigen::Vector3d p_LCcm = link.X_LCcm.translation();
    EXPECT_LT((g.X_LG * m.centroid - p_LCcm).norm(), 1e-3) << link.name;
    const Eigen::Matrix3d R = link.X_LCcm.linear().transpose() * g.X_LG.linear();
    const Eigen::Matrix3d I_mesh = link.mass / m.volume * R * m.inertia * R.transpose();
    EXPECT_LT((I_mesh - link.I_Ccm).cwiseAbs().maxCoeff(), 0.015 * link.I_Ccm.cwiseAbs().maxCoeff())
        << link.name << "\nmesh:\n"
        << I_mesh << "\nURDF:\n"
        << link.I_Ccm;
  }
  const double mean = std::accumulate(density.begin(), density.end(), 0.0) / density.size();
  for (double d : density) EXPECT_NEAR(d / mean, 1.0, 0.01);
}

// CalcUrdfLinkPoses against the chain's own FK, with a moved base and a replaced EPM mount (a
// scene's): the flange and EPM links must follow T and E, the moving links L1..L6.
TEST(ChainLoader, LinkPosesRoundTripThroughChainFramesWithSceneBaseAndMount) {
  const UrdfArm arm = LoadUrdfArm(kArmUrdf);
  controller::KinematicChain chain = arm.chain;
  chain.X_WA.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  chain.X_WA.rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  chain.X_TE = Eigen::Isometry3d::Identity();
  chain.X_TE.translation() = Eigen::Vector3d(0, 0, 0.12);  // axial mount
  std::mt19937_64 rng(12);
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = RandomQ(chain, rng);
    const std::vector<Eigen::Isometry3d> X_WL = CalcUrdfLinkPoses(chain, arm.links, q);
    const std::vector<Eigen::Isometry3d> X_WLi = controller::CalcLinkPoses(chain, q);
    ASSERT_EQ(X_WL.size(), arm.links.size());
    EXPECT_TRUE(X_WL[0].isApprox(chain.X_WA, 1e-14));
    for (int i = 0; i < 6; ++i) EXPECT_TRUE(X_WL[i + 1].isApprox(X_WLi[i], 1e-14));
    EXPECT_TRUE(X_WL[7].isApprox(controller::CalcFlangePose(chain, q), 1e-14));
    EXPECT_TRUE(X_WL[8].isApprox(controller::CalcEpmPose(chain, q), 1e-14));
    EXPECT_TRUE((X_WL[7].inverse() * X_WL[8]).isApprox(chain.X_TE, 1e-12));
  }
}

// Central differences, h = 1e-6 rad: truncation ~1e-13, roundoff eps |p| / h ~ 2e-10 m/rad; 1e-8 is
// a 50x margin (same budget as tests/controller/kinematics_test.cc, here on the loaded chain).
TEST(ChainLoader, LoadedChainJacobianMatchesCentralDifferences) {
  const UrdfArm arm = LoadUrdfArm(kArmUrdf);
  std::mt19937_64 rng(13);
  for (int s = 0; s < 50; ++s) {
    const Eigen::VectorXd q = RandomQ(arm.chain, rng);
    const Eigen::MatrixXd J = controller::CalcEpmJacobian(arm.chain, q);
    for (int k = 0; k < 6; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += 1e-6;
      qm[k] -= 1e-6;
      const Eigen::Isometry3d Xp = controller::CalcEpmPose(arm.chain, qp);
      const Eigen::Isometry3d Xm = controller::CalcEpmPose(arm.chain, qm);
      const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
      EXPECT_LT((J.block<3, 1>(0, k) - (Xp.translation() - Xm.translation()) / 2e-6).norm(), 1e-8);
      EXPECT_LT((J.block<3, 1>(3, k) - dR.angle() * dR.axis() / 2e-6).norm(), 1e-8);
    }
  }
}

// ------------------------------------------------------------------------------------ bad URDFs
// A small arm written inline (MuJoCo style): n revolute joints about z with box links, a flange and
// an EPM link. Each bad case edits one element of it.
struct ArmText {
  int revolute = 6;
  std::string limit = R"(<limit lower="-1" upper="1" velocity="2" effort="10"/>)";
  std::string limit_of_joint3;  // replaces joint 3's <limit> when set
  std::string mass_of_link2 = "1";
  std::string type_of_joint2 = "revolute";
  std::string visual_of_link1 =
      R"(<visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>)";
  std::string flange_joint_name = "flange";
};

std::string MakeUrdf(const ArmText& t) {
  std::string x = "<?xml version=\"1.0\"?>\n<robot name=\"test_arm\">\n";
  auto link = [&](const std::string& name, const std::string& mass, const std::string& extra) {
    x += "  <link name=\"" + name + "\">\n    <inertial><mass value=\"" + mass +
         "\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" "
         "izz=\"0.01\"/></inertial>\n" +
         (extra.empty() ? "" : "    " + extra + "\n") + "  </link>\n";
  };
  link("base", "1", "");
  for (int i = 1; i <= t.revolute; ++i) {
    link("l" + std::to_string(i), i == 2 ? t.mass_of_link2 : "1", i == 1 ? t.visual_of_link1 : "");
  }
  link("tool", "0.1", "");
  link("epm", "6", "");
  for (int i = 1; i <= t.revolute; ++i) {
    const std::string type = i == 2 ? t.type_of_joint2 : "revolute";
    const std::string limit = i == 3 && !t.limit_of_joint3.empty() ? t.limit_of_joint3 : t.limit;
    x += "  <joint name=\"j" + std::to_string(i) + "\" type=\"" + type +
         "\">\n    <parent link=\"" + (i == 1 ? std::string("base") : "l" + std::to_string(i - 1)) +
         "\"/><child link=\"l" + std::to_string(i) +
         "\"/>\n    <origin xyz=\"0 0 0.1\" rpy=\"0.3 0 0\"/><axis xyz=\"0 0 1\"/>\n    " + limit +
         "\n  </joint>\n";
  }
  x += "  <joint name=\"" + t.flange_joint_name + "\" type=\"fixed\"><parent link=\"l" +
       std::to_string(t.revolute) +
       "\"/><child link=\"tool\"/><origin xyz=\"0 0 0.05\"/></joint>\n";
  x += "  <joint name=\"epm_mount\" type=\"fixed\"><parent link=\"tool\"/><child link=\"epm\"/>"
       "<origin xyz=\"0 0 0.08\" rpy=\"0 1.5707963267948966 0\"/></joint>\n";
  x += "</robot>\n";
  return x;
}

class BadUrdf : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("capsim_chain_loader_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // The message of the UrdfError that loading `path` throws ("" if none).
  static std::string ErrorOf(const std::string& path,
                             const UrdfLoadOptions& options = UrdfLoadOptions()) {
    try {
      LoadUrdfArm(path, options);
    } catch (const UrdfError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(BadUrdf, TheInlineArmItselfLoads) {
  const std::string path = Write("good.urdf", MakeUrdf(ArmText()));
  const UrdfArm arm = LoadUrdfArm(path);
  EXPECT_EQ(arm.chain.dof(), 6);
  EXPECT_TRUE(arm.chain.X_LnT.translation().isApprox(Eigen::Vector3d(0, 0, 0.05)));
  EXPECT_TRUE(arm.chain.X_TE.translation().isApprox(Eigen::Vector3d(0, 0, 0.08)));
  EXPECT_EQ(arm.links[1].visuals.at(0).kind, UrdfGeometry::Kind::kBox);
  EXPECT_TRUE(arm.links[1].visuals.at(0).size.isApprox(Eigen::Vector3d::Constant(0.1)));
  // the status form gives the same chain
  controller::KinematicChain chain;
  std::string error;
  ASSERT_TRUE(LoadUrdfChain(path, &chain, &error)) << error;
  EXPECT_EQ(chain.dof(), 6);
}

TEST_F(BadUrdf, RejectsMissingFileNamingIt) {
  const std::string path = (dir_ / "nope.urdf").string();
  EXPECT_THAT(ErrorOf(path),
              ContainsRegex("nope\\.urdf: cannot read the URDF \\(expected an existing"));
}

TEST_F(BadUrdf, RejectsMalformedXmlNamingLine) {
  std::string text = MakeUrdf(ArmText());
  text.replace(text.find("</robot>"), 8, "</robt>");
  const std::string path = Write("malformed.urdf", text);
  EXPECT_THAT(ErrorOf(path),
              ContainsRegex("malformed\\.urdf:[0-9]+: malformed XML \\(column [0-9]+\\): "));
}

TEST_F(BadUrdf, RejectsWrongNumberOfRevoluteJoints) {
  ArmText t;
  t.revolute = 5;
  const std::string path = Write("five.urdf", MakeUrdf(t));
  EXPECT_THAT(ErrorOf(path),
              ContainsRegex("five\\.urdf: expected 6 revolute joints from 'base' to 'epm', "
                            "found 5 \\(j1, j2, j3, j4, j5\\)"));
  // the count is a parameter
  UrdfLoadOptions five;
  five.revolute_joints = 5;
  EXPECT_EQ(ErrorOf(path, five), "");
}

TEST_F(BadUrdf, RejectsLowerAboveUpperNamingJointAndLine) {
  ArmText t;
  t.limit_of_joint3 = R"(<limit lower="1.5" upper="1.2" velocity="2" effort="10"/>)";
  const std::string path = Write("flipped.urdf", MakeUrdf(t));
  EXPECT_THAT(ErrorOf(path),
              ContainsRegex("flipped\\.urdf:[0-9]+: joint 'j3' <limit>: expected lower <= "
                            "upper \\(rad\\), got lower 1\\.5 > upper 1\\.2"));
}

TEST_F(BadUrdf, RejectsZeroAndNegativeVelocityLimits) {
  for (const std::string v : {"0", "-1"}) {
    ArmText t;
    t.limit_of_joint3 = "<limit lower=\"-1\" upper=\"1\" velocity=\"" + v + "\" effort=\"10\"/>";
    const std::string path = Write("velocity.urdf", MakeUrdf(t));
    EXPECT_THAT(ErrorOf(path),
                ContainsRegex("velocity\\.urdf:[0-9]+: joint 'j3' <limit velocity>: expected a "
                              "speed limit > 0 \\(rad/s\\), got " +
                              v));
  }
}

TEST_F(BadUrdf, RejectsMissingMeshNamingLinkAndPath) {
  ArmText t;
  t.visual_of_link1 =
      R"(<visual><geometry><mesh filename="meshes/absent.obj" scale="0.001 0.001 0.001"/></geometry></visual>)";
  const std::string path = Write("mesh.urdf", MakeUrdf(t));
  EXPECT_THAT(ErrorOf(path),
              ContainsRegex("mesh\\.urdf:[0-9]+: link 'l1' <visual> mesh 'meshes/absent\\.obj': "
                            "expected an existing mesh file, not found at .*/meshes/absent\\.obj"));
  // present, it is resolved relative to the URDF, not to the working directory
  fs::create_directories(dir_ / "meshes");
  Write("meshes/absent.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const UrdfArm arm = LoadUrdfArm(path);
  EXPECT_EQ(arm.links[1].visuals.at(0).mesh,
            (dir_ / "meshes" / "absent.obj").lexically_normal().string());
  EXPECT_TRUE(arm.links[1].visuals.at(0).scale.isApprox(Eigen::Vector3d::Constant(0.001)));
}

TEST_F(BadUrdf, RejectsNonPositiveMass) {
  for (const std::string m : {"0", "-2"}) {
    ArmText t;
    t.mass_of_link2 = m;
    const std::string path = Write("mass.urdf", MakeUrdf(t));
    EXPECT_THAT(ErrorOf(path),
                ContainsRegex("mass\\.urdf:[0-9]+: link 'l2' <inertial><mass>: expected a "
                              "mass > 0 \\(kg\\), got " +
                              m));
  }
}

TEST_F(BadUrdf, RejectsUnphysicalInertiaZeroAxisAndMissingVelocity) {
  std::string text = MakeUrdf(ArmText());
  // link base: ixx 0.01 -> 0.5 breaks the triangle inequality (0.5 > 0.01 + 0.01)
  text.replace(text.find("ixx=\"0.01\""), 11, "ixx=\"0.5\"");
  EXPECT_THAT(
      ErrorOf(Write("inertia.urdf", text)),
      ContainsRegex(
          "inertia\\.urdf:[0-9]+: link 'base' <inertial><inertia>: expected a physical inertia"));
  text = MakeUrdf(ArmText());
  text.replace(text.find("<axis xyz=\"0 0 1\"/>"), 20, "<axis xyz=\"0 0 0\"/>");
  EXPECT_THAT(
      ErrorOf(Write("axis.urdf", text)),
      ContainsRegex("axis\\.urdf:[0-9]+: joint 'j1' <axis>: expected a nonzero rotation axis"));
  ArmText t;
  t.limit_of_joint3 = R"(<limit lower="-1" upper="1" effort="10"/>)";
  EXPECT_THAT(ErrorOf(Write("novelocity.urdf", MakeUrdf(t))),
              ContainsRegex("novelocity\\.urdf:[0-9]+: joint 'j3' <limit>: expected a velocity "
                            "attribute \\(rad/s\\)"));
  // what urdfdom rejects by itself is passed on with its reason
  std::string duplicated = MakeUrdf(ArmText());
  duplicated.replace(duplicated.find("<link name=\"l3\">"), 16, "<link name=\"l2\">");
  EXPECT_THAT(ErrorOf(Write("duplicate.urdf", duplicated)),
              ContainsRegex("duplicate\\.urdf: not a valid URDF: .*l2.*not unique"));
}

TEST_F(BadUrdf, RejectsContinuousJointOnTheChain) {
  ArmText t;
  t.type_of_joint2 = "continuous";
  EXPECT_THAT(ErrorOf(Write("continuous.urdf", MakeUrdf(t))),
              ContainsRegex(
                  "continuous\\.urdf:[0-9]+: joint 'j2' \\(type continuous\\): expected revolute"));
}

TEST_F(BadUrdf, RejectsPrismaticJointOnTheChain) {
  ArmText t;
  t.type_of_joint2 = "prismatic";
  const std::string path = Write("prismatic.urdf", MakeUrdf(t));
  EXPECT_THAT(ErrorOf(path),
              ContainsRegex("prismatic\\.urdf:[0-9]+: joint 'j2' \\(type prismatic\\): expected "
                            "revolute \\(with limits\\) or fixed"));
}

TEST_F(BadUrdf, RejectsMissingFlangeJointAndMissingTip) {
  ArmText t;
  t.flange_joint_name = "wrist_plate";
  const std::string path = Write("noflange.urdf", MakeUrdf(t));
  EXPECT_THAT(
      ErrorOf(path),
      ContainsRegex("noflange\\.urdf: expected a fixed joint 'flange' \\(the tool "
                    "flange\\) between the last revolute joint 'j6' and the tip link 'epm'"));
  UrdfLoadOptions tip;
  tip.tip_link = "magnet";
  EXPECT_THAT(ErrorOf(Write("good.urdf", MakeUrdf(ArmText())), tip),
              ContainsRegex("good\\.urdf: link 'magnet' not found \\(expected the tip link"));
}

TEST_F(BadUrdf, StatusFormReportsLineAndDetailWithoutTheFileName) {
  ArmText t;
  t.limit_of_joint3 = R"(<limit lower="1.5" upper="1.2" velocity="2" effort="10"/>)";
  const std::string path = Write("flipped.urdf", MakeUrdf(t));
  controller::KinematicChain chain;
  std::string error;
  EXPECT_FALSE(LoadUrdfChain(path, &chain, &error));
  EXPECT_THAT(error, ContainsRegex("^line [0-9]+: joint 'j3' <limit>: expected lower <= upper"));
}

}  // namespace
}  // namespace capsim::sim
