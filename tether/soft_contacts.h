#pragma once
// Soft (compliant) contacts of the tether links and the capsule with static obstacles of any shape
// Bullet has (box, sphere, cylinder, plane, convex hull, triangle mesh), solved inside the
// tether's backward-Euler step in O(links): no solver rows.
//
// Finding the contacts. Bullet's broadphase (the collision world's, when one is set) gives the
// obstacles whose bounds meet each body's bounding sphere grown by what it can travel in the step;
// Bullet's narrowphase (tether/sphere_query.h) gives each contact sphere's distance, normal and
// point on every such obstacle, with a mesh's triangles from its BVH. Boxes and cylinders are the
// exceptions (ContactObstacle): a box's sphere distance is the closed form DistanceSphereBox
// below, equal to Bullet's sphere-box algorithm on its faces (Bullet's box rounds its edges by the
// shape margin; ours are sharp; tests/tether/sphere_query_test.cc), which keeps the shipped
// scenes' numbers bit for bit; a cylinder's is DistanceSphereCylinder, exact where Bullet's GJK
// is not.
//
// Why. Bullet's multibody contact rows each cost O(dofs) to build and to apply per iteration, so a
// tether lying on the floor costs O(links^2) per step (about 1.3 ms at 40 links). And the rows
// see the bare mass matrix M, not the M + hH (+ the contacts' impedance) of the implicit springs:
// a row's impulse is answered one step late by the stiff implicit terms, and that explicit
// coupling makes 40- and 80-link tethers blow up. Here every contact is in the same linear solve
// as the springs.
//
// Model. Each body carries contact points: spheres fixed in the body (tether links: P spheres of
// the tether radius on the axis at x = ((j + 1/2) / P - 1/2) l, the half-link midpoints for P = 2,
// with P = max(2, ceil(l / 2 diameters)) in the tether builder;
// a pill-shaped capsule: the two centres of its end hemispheres, radius = the shell radius), or the
// two rims of a rounded cylinder (the flat-ended capsule shell: per rim the point of the rim circle
// deepest toward the box, plus four fixed rim points when the axis is within 30 deg of the box
// normal, each a sphere of the rounding radius). A sphere that penetrates a box by delta > 0 along
// the obstacle's outward normal n gets, at its deepest point p, the force of an isotropic spring-damper
//   f = k (delta n - s) - c v_p,
// with s the tangential "bristle" stretch: the integral of the contact point's tangential material
// velocity since the contact began (stick), until the tangential part exceeds the Coulomb cone
// mu f_n (mu = the smaller of the body's and the box's coefficient, as for Bullet's contacts here):
// then the contact slides, its tangential force a damper -D_t v_t whose D_t makes it mu f_n at the
// slip speed (of the step before, or iterated over the passes), and the bristle is reset to that
// force. A damper cannot
// reverse the slip (a constant friction force can, and did: it pumped energy into 40-link tethers
// when the passes ran out), so every mode is passive. Rolling moves the material point at the
// contact by nothing, so it stretches no bristle: rolling is free, as for a rigid contact. Tether
// links do not roll (ContactShape::rolls): their contact force acts on the axis, and their roll
// about it is damped by the contact's tangential impedance at the surface, D r^2 (an angular load).
// Backward Euler, linearized, like the joint springs (tether/joint_springs.h): at the end of the step
// delta and s have moved by h v_p, so f(v+) = k (delta n - s) - D v_p+, D = c + h k (isotropic while
// sticking; D n n^T + D_t (I - n n^T) and no bristle while sliding). With J_p = [-[r]x, I] the
// point's Jacobian on its body's COM velocity, the body gets the Cartesian load
//   inertia h J_p^T D J_p,  impulse h J_p^T (k (delta n - s) - D v_p,free)   (tether/articulated_solve.h),
// solved together with the joint springs in one articulated-body pass. Contacts are found at the
// start of the step, each in the mode it ended the last step in: touching (delta > 0), or
// speculative, a gap the point closes within the step at its unconstrained speed (delta < 0: the
// spring then acts from the moment of touch, instead of starting a step late with up to h v of
// penetration and 1/2 k (h v)^2 of energy from nothing). A touching contact stays a linear
// spring-damper to the end of the step (no release within a step: passive, at the cost of a pull
// of at most k times the separation reached within the step; releasing contacts whose linearized
// force turns to a pull makes whole chains of contacts flip, run out of passes and pump energy);
// a speculative one that does not push at the end of the step is dropped (re-solved
// without it while passes remain). After a solve
// each contact's end-of-step force is checked: a sticking force outside the cone mu max(f_n, 0)
// makes it slide, a sliding contact whose damper would need more than the stick impedance sticks,
// and a sliding one whose slip speed changed by more than 5 % gets its D_t again; any change
// re-solves, at most `passes` solves per step (each O(links)), the last one's modes being those
// solved. The step's end decides the modes the next step starts in, and the bristle is capped at
// the cone, k |s| <= mu f_n (a contact kept sticking outside the cone when the passes ran out
// would otherwise carry its excess friction into every later step). With passes = 1 (the default)
// friction is lagged by one step: no re-solve, the modes and slide dampers of the step before (a
// new contact starts in the mode its stick force at the unconstrained speed asks for); and a
// speculative contact then acts through its whole step even where it does not push by its end (its
// spring starts at the touch: it damps the point's normal motion for that step, a pull if the
// point leaves; passive, and the energy tests in tests/tether/soft_contacts_test.cc run with one
// pass), reported as no contact.
// On the sine scene (2 trials, 30 s, dt 1 ms) the lateral mean deviation is 2.621 mm with 1 pass,
// 2.604 with 2 (1.8 solves per step), 2.614 with 4 (2.7 solves, 45 % of the steps at the limit:
// tether links at the cone's edge flip stick <-> slide from pass to pass); without the cap,
// 2 passes give 6.4 mm. A slide damper carried into the next step while f_n drops (a lift-off)
// gives friction above the cone for that step: bounded, one step long.
// A resting tether sinks by its weight per length / stiffness (0.49 N/m / 1e5 N/m^2 = 5 um at the
// defaults) and does not creep while it sticks (the bristle holds it).
#include <limits>
#include <array>
#include <limits>
#include <memory>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>
#include <bullet/BulletDynamics/Featherstone/btMultiBody.h>

class btCollisionObject;
class btCollisionWorld;

#include "tether/articulated_solve.h"
#include "tether/chain_colliders.h"

namespace capsim::tether {

struct ContactBox {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // box centre and axes
  Eigen::Vector3d half_extents = Eigen::Vector3d::Ones();   // m
  double friction = 0.3;                                    // Coulomb coefficient
};

// A cylinder along its Bz, its rims rounded by `rounding` (Bullet's cylinder with that margin).
struct ContactCylinder {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // centre and axes
  double radius = 0, half_length = 0, rounding = 0;         // m
};

// A static body the contacts touch: its Bullet collision object (shape and pose), its friction,
// and for a box or a cylinder its closed form (below). Bullet's GJK, which it would use for a
// sphere against a cylinder, stops 7 um and 1.3 deg short of the exact point on the curved side of
// a 20 mm cylinder (tests/tether/sphere_query_test.cc): the closed form is exact.
struct ContactObstacle {
  std::shared_ptr<const btCollisionObject> object;
  double friction = 0.3;
  // the coefficient of its contacts with the tether ([0]) and with the capsule ([1]); NaN: the
  // smaller of the two bodies' (a scene's contacts: list sets them, scene/pair_friction.h)
  std::array<double, 2> pair_friction = {std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::quiet_NaN()};
  std::optional<ContactBox> box;
  std::optional<ContactCylinder> cylinder;
  // a triangle mesh: each triangle's normal in W (its counter-clockwise winding), which makes it
  // one-sided (tether/sphere_query.h); empty: two-sided
  std::vector<Eigen::Vector3d> triangle_normals_W;
};
// A box as an obstacle that owns its Bullet shape and object (tests, tools; the world's boxes are
// its own collision objects).
ContactObstacle BoxObstacle(const ContactBox& box);

// The contact points of one body (a multibody link, -1: the base) and their spring-damper.
struct ContactShape {
  enum class Kind { kSpheres, kRoundedCylinder };
  int link = 0;
  Kind kind = Kind::kSpheres;
  // kSpheres: sphere centres in the body's COM frame. kRoundedCylinder: the two rim-circle centres.
  std::vector<Eigen::Vector3d> centres_B;
  double radius = 0;       // m: the spheres' radius (kRoundedCylinder: the rims' rounding)
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitZ();  // kRoundedCylinder: the cylinder axis (unit)
  double rim_radius = 0;   // kRoundedCylinder: radius of the rim circles, m
  double stiffness = 0;    // k per contact point, N/m (normal and tangential)
  double damping = 0;      // c per contact point, N s/m
  double friction = 0.3;   // Coulomb coefficient of the body
  int body = 0;            // 0 the tether, 1 the capsule: the index into the pair coefficients
  // true: the contact force acts at the deepest point of the sphere's surface, so friction can
  // roll the body (the capsule). false: on the sphere's centre (the tether axis): friction slides
  // the tether but exerts no moment about its axis. A 6 mm tether dragged sideways at 0.4 m/s would
  // roll at v / r ~ 130 rad/s about its axis, whose moment of inertia is ~2e-9 kg m^2, and such spin
  // through bent spherical joints is where explicit position integration gains energy (enough to
  // make a 40-link tether blow up); a real tether's roll is held by its own torsion and drag.
  bool rolls = true;
};

// The tether's links as contact shapes: P spheres per link (stiffness and damping given per metre
// of tether, shared among the link's P points).
std::vector<ContactShape> TetherLinkShapes(const std::vector<int>& links, double link_length,
                                           double radius, double friction,
                                           double stiffness_per_length, double damping_per_length,
                                           int points_per_link = 2);

// Signed distance from a sphere to a box (negative: penetration), the box's outward normal at the
// sphere's deepest point and that point projected onto the box surface. Exact for a sphere whose
// centre is outside; inside, the nearest face.
struct SphereBoxDistance {
  double distance = 0;                             // m
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d surface_point_W = Eigen::Vector3d::Zero();
};
SphereBoxDistance DistanceSphereBox(const ContactBox& box, const Eigen::Vector3d& centre_W, double radius);
// The same for a rounded cylinder: exact (the core cylinder of radius - rounding and
// half_length - rounding, grown by the rounding).
SphereBoxDistance DistanceSphereCylinder(const ContactCylinder& cylinder, const Eigen::Vector3d& centre_W,
                                         double radius);

// Spatial velocity (omega, v of the COM, world axes) of every body of `body`, index link + 1
// (0 = the base), from its current velocity vector.
void BodyVelocities(const btMultiBody& body, std::vector<Eigen::Matrix<double, 6, 1>>* out);

class SoftContacts {
 public:
  // N: a stick/slide change that moves a contact force by less than this does not trigger
  // another pass (1e-5 of a 20 mm tether link's weight, 6.7 mN)
  static constexpr double kForceTolerance = 1e-7;
  static constexpr int kMaxPasses = 16;  // the most solves per step a caller may ask for

  // passes: solves per step at most, 1..kMaxPasses (1: lagged friction, see above); else throws
  // std::invalid_argument.
  SoftContacts(std::vector<ContactShape> shapes, std::vector<ContactObstacle> obstacles, int passes = 1);
  ~SoftContacts();
  // Obstacles in this collision world are found by its broadphase, through the chain's bodies
  // (SetChainBodies); without one, without the chain's bodies, or for an obstacle not in it, by
  // their bounds, one by one. Once; the world must outlive this.
  // body: the multibody the shapes' links belong to (its poses cached by forwardKinematics).
  void SetCollisionWorld(btCollisionWorld* world, const btMultiBody& body);
  // The shapes as bodies of the collision world (tether/chain_colliders.h): body i is shape i, in
  // chain order. They join the world given to SetCollisionWorld, pairing with its static bodies
  // (the obstacles each shape may touch in a step) and its arm; with self_contacts, with each
  // other too: the tether touches itself and the capsule. A pair's contact acts, implicitly, on
  // the body earlier in the chain (a tether link: the lighter), with the other seen as an obstacle
  // moving at its free velocity; its reaction acts on the other body in the next step (a lag of
  // one step, as friction's: momentum is exchanged in full, one step late). Friction as against
  // obstacles, mu the smaller of the two bodies'.
  void SetChainBodies(std::vector<ChainBody> bodies, bool self_contacts);
  bool self_contacts() const { return chain_ && chain_->self_pairs(); }
  // The coefficient of the self contacts between the tether's links and between the tether and
  // the capsule; NaN (the default): the smaller of the two bodies'.
  void SetSelfPairFriction(double tether_tether, double tether_capsule);
  const ChainColliders* chain() const { return chain_.get(); }  // null unless set

  // Start of a step h (positions cached by forwardKinematics; velocities v_free after Bullet's
  // pass, or the start-of-step v for the whole step, where the solve adds the rest): finds the
  // contacts, each in the mode it ended the last step in (a new one: see above). "Free" below means these velocities. free_acceleration (whole step;
  // per body, index link + 1, (alpha, a) of the COM, world axes): what the step's forces would add
  // to them, used only to find the speculative contacts (gaps closed within the step) as with
  // v_free: a capsule pulled by newtons at a barrier closes ~1 mm per step from rest.
  void Begin(const btMultiBody& body, double h,
             const std::vector<Eigen::Matrix<double, 6, 1>>* free_acceleration = nullptr);
  // The loads of the current contact modes, added into loads (size links + 1, index link + 1).
  void AddLoads(std::vector<BodyLoad>* loads) const;
  // After a solve: each contact's end-of-step force from the solver's body deltas; changes modes
  // (slide, stick) where the force says so. True if anything changed (solve again).
  bool Update(const ArticulatedSolver& solver);
  // After the last solve: the end-of-step forces and the bristles for the next step.
  void Commit(const ArticulatedSolver& solver);

  // Reporting, as of the last Commit. shape < 0: every shape.
  int ActiveContacts() const;                                 // contacts that carried a force
  Eigen::Vector3d ForceOnObstacle(int obstacle, int shape = -1) const;  // N, exerted by the bodies on it
  double MaxPenetration(int obstacle, int shape = -1) const;  // m, deepest point into it (0: none)
  double ElasticEnergy() const;  // J, 1/2 k (delta^2 + |s|^2) summed, at the end of the last step
  int passes() const { return passes_; }                      // solves of the last step
  // Every body's (omega, v of the COM), world axes, index link + 1, as Begin read them.
  const std::vector<Eigen::Matrix<double, 6, 1>>& body_velocities() const { return velocities_; }
  const std::vector<ContactObstacle>& obstacles() const { return obstacles_; }
  const std::vector<ContactShape>& shapes() const { return shapes_; }

 private:
  enum class Mode { kStick, kSlide, kOff };  // kOff: a speculative contact that did not touch
  struct Active {
    int key = 0;          // into bristles_
    int shape = 0;
    int link = 0;         // multibody link
    int box = 0;          // obstacle; -1: another body of the chain (other_link)
    int other_link = 0;
    Eigen::Vector3d r_other = Eigen::Vector3d::Zero();  // its contact point - its COM (W)
    Mode mode = Mode::kStick;
    Eigen::Vector3d n, r, s, v_free;  // normal, p - COM, bristle, point velocity (W)
    double delta = 0, k = 0, c = 0, mu = 0;  // delta < 0: a gap (speculative)
    bool speculative = false;
    Eigen::Vector3d roll_axis, w_free;  // non-rolling bodies: the axis (W) and the body's omega
    double radius = 0;
    double slide_damping = 0;  // tangential damper while sliding, N s/m (gives mu f_n)
    Eigen::Vector3d force = Eigen::Vector3d::Zero();        // on the body, end of step (last Update)
    Eigen::Vector3d v_end = Eigen::Vector3d::Zero();        // the point's velocity then (W)
    double delta_end = 0;                                   // the spring's state at the end of the
    Eigen::Vector3d s_end = Eigen::Vector3d::Zero();        // step (Commit), for the energy
  };
  struct Bristle {
    bool touching = false;
    Eigen::Vector3d s_W = Eigen::Vector3d::Zero();
    bool sliding = false;      // the mode it ended the last step in
    double slide_damping = 0;  // and its damper, N s/m
  };
  // A contact sphere near obstacle b: its key, centre and the obstacle's distance, normal, point.
  struct Candidate {
    double scale = 1;  // of the shape's stiffness and damping (a shell's side circles share them)
    int key = 0;
    Eigen::Vector3d centre_W;
    double distance = 0;
    Eigen::Vector3d normal_W, surface_point_W;
  };
  // The contact spheres of a body of shape kSpheres (any obstacle) or of a rounded cylinder
  // against a box or cylinder obstacle (its rim points depend on the obstacle's normal).
  void Candidates(const ContactShape& shape, const Eigen::Isometry3d& X_WB, int box_index,
                  std::vector<Eigen::Vector3d>* centres_W) const;
  // The five rim points of one rim of centre c (see Candidates) toward normal n.
  static void RimPoints(const ContactShape& shape, const Eigen::Vector3d& axis_W,
                        const Eigen::Vector3d& c, const Eigen::Vector3d& n,
                        std::vector<Eigen::Vector3d>* points_W);
  // Bullet's narrowphase for a non-box obstacle: the candidates within skip_beyond.
  void QueryObstacle(int shape_index, const Eigen::Isometry3d& X_WB, int obstacle, double skip_beyond,
                     std::vector<Candidate>* out);
  int Key(int shape_index, int candidate, int obstacle, int rank) const;
  // Starts a contact in the mode its bristle ended the last step in (a new one: in the mode its
  // stick force at the free velocity asks for) and adds it to the step's contacts.
  void Activate(Active* contact, Bristle* bristle, const Eigen::Vector3d& v_p_free);
  // The pair contacts of the chain's bodies (SetChainBodies), after the obstacles'.
  void AddSelfContacts(const btMultiBody& body, double h,
                       const std::vector<Eigen::Matrix<double, 6, 1>>* free_acceleration);
  // The closed form of box obstacle b (cylinders take the generic path, QueryObstacle).
  SphereBoxDistance BoxDistance(int b, const Eigen::Vector3d& centre_W, double radius,
                                       double skip_beyond = std::numeric_limits<double>::infinity()) const;
  // Obstacles near shape si, ascending: those the broadphase paired with its body in the chain's
  // last Update, and those not in the world whose bounds meet the sphere (centre, radius).
  void NearObstacles(int si, const Eigen::Vector3d& centre_W, double radius, std::vector<int>* out) const;
  int CandidateCount(int shape_index) const;
  Eigen::Matrix3d Impedance(const Active& a) const;  // D of the current mode
  // The mode and slide damper a contact's end-of-step force and velocity (force, v_end) ask for,
  // updated in *mode, *damper (from a's, or Commit's copies for the next step); true if that
  // changes the mode or the damper by more than the tolerances (a 5 % dead band on the damper, to
  // spare a re-solve). exact: the damper is set even within the dead band.
  bool Reclassify(const Active& a, Mode* mode, double* damper, bool exact = false) const;
  Eigen::Vector3d EndForce(const Active& c, const ArticulatedSolver& solver, Eigen::Vector3d* v_end) const;

  // contacts kept per (contact sphere, obstacle): a mesh touched at a corner of two walls gives two
  static constexpr int kPointsPerPair = 2;
  std::vector<ContactShape> shapes_;
  std::vector<ContactObstacle> obstacles_;
  std::vector<int> key_offset_;  // per shape, into bristles_
  // per rounded-cylinder shape, the circles its contact points lie on against an obstacle that is
  // not a box: the two rims and others between them, at most four roundings apart (body frame).
  // Against a flat face the rims alone are exact; against a curved or faceted wall (a lumen, a
  // post) the middle of the side, or of an end face, would touch first and sink unresisted: a
  // capsule pressed into a bend's convex inner wall crossed it between its rims. The circles
  // share the rims' stiffness (each point k * 2 / circles), so that a flat wall carries the shell
  // as the rims alone do.
  std::vector<std::vector<Eigen::Vector3d>> circles_B_;
  std::vector<double> shape_reach_, box_reach_;  // bounding-sphere radii about COM / box centre, m
  std::vector<Eigen::Isometry3d> box_inverse_;   // per obstacle, X_BW (world -> obstacle)
  std::vector<Eigen::AlignedBox3d> bounds_W_;    // per obstacle, its bounds (infinite: a plane)
  std::unordered_map<const btCollisionObject*, int> obstacle_index_;
  btCollisionWorld* world_ = nullptr;
  const btMultiBody* body_ = nullptr;  // given with the world
  struct Narrowphase;                            // the dispatcher of the queries
  std::unique_ptr<Narrowphase> narrowphase_;     // null: every obstacle is a box
  std::vector<int> near_;                        // scratch
  std::vector<Candidate> candidates_;            // scratch
  // the chain's bodies in the world (their pairs), and the self contacts
  std::unique_ptr<ChainColliders> chain_;
  // [body a][body b] (0 the tether, 1 the capsule); NaN: the smaller of the two
  double self_pair_friction_[2][2] = {{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()},
                                      {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()}};
  std::unordered_map<std::uint64_t, int> pair_bristle_;  // (body a, body b) -> index into bristles_
  std::vector<int> pair_keys_touching_;          // bristles of pairs touching at the last Begin
  struct Reaction {
    int link = 0;
    Eigen::Vector3d r = Eigen::Vector3d::Zero(), force = Eigen::Vector3d::Zero();  // W
  };
  std::vector<Reaction> reactions_;              // on the later bodies, from the last Commit
  std::vector<double> travel_;                   // per shape, this step's reach, m
  double h_ = 0;
  std::vector<Bristle> bristles_;  // per (shape, candidate point, box)
  std::vector<Active> active_;
  std::vector<Eigen::Matrix<double, 6, 1>> velocities_;  // scratch, per body
  std::vector<Eigen::Vector3d> centres_;                 // scratch
  int max_passes_ = 1;
  int passes_ = 0;
  bool forces_current_ = false;  // the last Update changed nothing: its forces are the step's
};

}  // namespace capsim::tether
