#pragma once
// The mechanics interface: one planar multibody simulation of a Body in a Medium, with its own
// state (model and state apart). Two backends sit behind it: ODE and a hand-written maximal-
// coordinate Newton-Euler reference (Eigen). World axes: x forward (the initial heading), y to
// the left, z up; the body lies in z = 0.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/geometry.hpp"
#include "animat/engine/medium.hpp"

namespace animat::engine {

struct Twist2 {
  double vx_m_s = 0.0;
  double vy_m_s = 0.0;
  double omega_rad_s = 0.0;
};

struct Wrench2 {
  double fx_n = 0.0;
  double fy_n = 0.0;
  double torque_nm = 0.0;  // about z through the link centre
};

// Input of one step. torque_nm: one per joint of the Body, trunk joints then limb joints
// (Body::joints order), > 0 increases that joint's angle. stance: one per limb, 1 = foot on the
// ground. A foot is pinned at the step where stance goes 0 → 1 and released when it goes 1 → 0;
// pins exist on ground only (in water and vacuum stance is ignored).
// stiffness/damping: empty, or one per joint: a joint spring-damper T = −k Δφ − c dΔφ/dt (k in
// N·m/rad, c in N·m·s/rad, both finite and ≥ 0) that the backend treats implicitly, solved with
// the constraints (backward Euler in Δφ and its rate: T = −k (Δφ + dt Δφ') − c Δφ' at the end of
// the step), on top of the explicit torque_nm. Both backends use that one discretisation.
struct Actuation {
  std::vector<double> torque_nm;
  std::vector<std::uint8_t> stance;
  std::vector<double> stiffness_nm_per_rad;
  std::vector<double> damping_nms_per_rad;

  static Actuation zero(const Body& body);
};

// Per-link forces of the last completed step, one Wrench2 per link in each bucket, world frame,
// about the link centre. `constraint` is the resultant of the joint and foot-pin reactions.
struct ForceBuckets {
  std::vector<Wrench2> muscle;
  std::vector<Wrench2> water;
  std::vector<Wrench2> ground;
  std::vector<Wrench2> constraint;
};

// The link state a medium's force law reads, at the start of a step: one entry per link.
struct LinkStates {
  std::span<const Pose2> poses;
  std::span<const Twist2> velocities;
  std::span<const double> cos_theta, sin_theta;  // of each link's heading
};

// Each medium's force law, in one place (engine/src/medium.cpp): fills `out.water` and
// `out.ground` (one Wrench2 per link; a bucket the medium does not use is zero). Both backends
// take it through Mechanics::compute_applied_forces, so a new medium touches medium.hpp/.cpp
// and its scene-schema entry only.
void medium_forces(const Medium& medium, const Body& body, const LinkStates& links, ForceBuckets& out);

struct MechanicsStatus {
  bool diverged = false;
  std::string reason;   // e.g. "link 3 speed 1.2e+03 m/s exceeds 100 m/s at t = 0.0125 s"
  double time_s = 0.0;  // simulated time when divergence was detected
};

// Placement at time 0. The head link's centre at `head`; each joint at the given angle (one per
// Body joint; empty = all 0: straight trunk along the head's heading, limbs perpendicular,
// numerics). All links start with the same velocity `velocity` (rigid translation of the
// whole body plus a common ω) unless link_velocities (one per link) is given.
struct InitialState {
  Pose2 head;
  std::vector<double> joint_angles_rad;
  Twist2 velocity;
  std::vector<Twist2> link_velocities;
};

// How the ODE backend keeps the motion planar (measured in docs/performance.md):
//  - BallProjected: a 3-row ball joint per joint (no rotation rows at all); after every step each
//    body is projected back onto the plane (z, v_z, ω_x, ω_y zeroed; rotation about z only), as
//    ODE's Plane2D demo does. All applied forces are in-plane, so nothing else is needed.
//  - HingeRootPlane2D: a 5-row z-axis hinge per joint and a Plane2D joint on the head only (the
//    hinges carry planarity down the chain); the head is projected after every step.
//  - HingePlane2DEach: a hinge per joint and a Plane2D per body (3 rows repeated per joint).
enum class OdePlanarScheme { BallProjected, HingeRootPlane2D, HingePlane2DEach };

// How the muscle stage hands the muscles' restoring part −β(M_L + M_R + γ)Δφ − δ dΔφ/dt to the
// mechanics (engine::muscle_actuation reads it):
//  - Explicit: the whole torque from the state at the start of the step (the paper's model as
//    written; stable while δ dt / I and k dt² / I of the lightest link stay well below 2).
//  - Implicit: α(M_L − M_R) explicit, the spring-damper through Actuation's stiffness/damping,
//    backward Euler inside the constraint solve; stable for any δ and k at any dt.
enum class MuscleScheme { Explicit, Implicit };

struct MechanicsOptions {
  double erp = 0.2;                        // fraction of constraint error corrected per step (both backends)
  double max_speed_m_s = 100.0;            // a link faster than this means the run diverged
  double max_angular_speed_rad_s = 1.0e4;  // a link spinning faster than this means the run diverged
  OdePlanarScheme ode_scheme = OdePlanarScheme::BallProjected;
  // Constraint force mixing (both backends; ODE's meaning: A + (cfm/dt)·I). Regularises the
  // redundant z row of ODE's ball joints and near-singular pinned configurations.
  double cfm = 1.0e-10;
  MuscleScheme muscles = MuscleScheme::Explicit;
};

enum class Backend { Ode, Reference };
const char* to_string(Backend);
const char* to_string(MuscleScheme);

// The parts of one ODE step, in order, for a benchmark that times them apart (docs/performance.md,
// "The walking stage"): foot pins made and removed (Pins), the applied forces computed and handed
// to ODE (Forces), ODE's constraint solve and integration, the pins' reaction rows included
// (Solve), the state read back and checked (Read).
enum class StepPart : std::uint8_t { Pins, Forces, Solve, Read };
inline constexpr std::size_t kStepPartCount = 4;

class StepObserver {
 public:
  virtual ~StepObserver() = default;
  // Called at the end of each part; pinned_feet: feet pinned during this step's solve.
  virtual void after(StepPart part, int pinned_feet) = 0;
};

class Mechanics {
 public:
  virtual ~Mechanics() = default;
  Mechanics(const Mechanics&) = delete;
  Mechanics& operator=(const Mechanics&) = delete;

  // One semi-implicit Euler step of dt_s (> 0): forces from the state at the start of the step,
  // velocities updated with the constraint reactions, then positions from the new velocities.
  // Returns false once the run has diverged (non-finite torque, non-finite state, or a speed
  // above the limits): status() then holds the reason, the state is that of the failing step and
  // further calls do nothing and return false. A wrongly sized actuation or a dt that is not
  // finite and > 0 is a programming error: std::invalid_argument.
  virtual bool step(const Actuation& actuation, double dt_s) = 0;
  virtual Backend backend() const = 0;
  // Largest out-of-plane deviation seen right after any step, before any projection back onto
  // the plane: max of |z| (m) and the x, y quaternion components. 0 for the reference backend,
  // which is planar by construction.
  virtual double out_of_plane_drift() const { return 0.0; }

  const Body& body() const { return body_; }
  const Medium& medium() const { return medium_; }
  const MechanicsOptions& options() const { return options_; }
  double time_s() const { return time_s_; }
  const MechanicsStatus& status() const { return status_; }
  // Told the end of each part of every step (the ODE backend only; nullptr = none). Not owned.
  void set_step_observer(StepObserver* observer) { observer_ = observer; }

  const std::vector<Pose2>& link_poses() const { return poses_; }
  const std::vector<Twist2>& link_velocities() const { return velocities_; }
  const Pose2& link_pose(int link) const { return poses_[link]; }
  const Twist2& link_velocity(int link) const { return velocities_[link]; }

  // Joint angle (rad, relative to its rest angle, wrapped to (−π, π]) and its rate (rad/s), with
  // the conventions of body.hpp's Joint; identical on both backends.
  double joint_angle(int joint) const;
  double joint_rate(int joint) const;
  void joint_angles(std::vector<double>& out) const;
  void joint_rates(std::vector<double>& out) const;

  // Foot = limb link centre + (length/2)(cos θ, sin θ) (docs/trace-format.md).
  Vec2 foot_position(int limb) const;
  bool foot_pinned(int limb) const { return pinned_[limb] != 0; }
  Vec2 foot_pin_point(int limb) const { return pin_points_[limb]; }

  // The muscle bucket includes the implicit spring-damper torque of the step (Actuation).
  const ForceBuckets& forces() const { return forces_; }

  // Whole-body quantities (for metrics and tests).
  Vec2 centre_of_mass() const;
  Vec2 centre_of_mass_velocity() const;
  Vec2 linear_momentum() const;
  double angular_momentum_z(Vec2 about) const;  // kg·m²/s
  double kinetic_energy() const;                // J

 protected:
  Mechanics(const Body& body, const Medium& medium);
  // Computes the muscle bucket and the medium's buckets (medium_forces) from the current state,
  // and their per-link sum into applied_, the one force a backend applies. Fills the link
  // orientation cache first: a backend that already holds cos θ, sin θ of every link (ODE's unit
  // quaternion gives them without libm) fills cos_theta_/sin_theta_ itself and passes true.
  void compute_applied_forces(const Actuation& actuation, bool orientation_cached = false);
  // Checks the actuation before a step; sets status_ and returns false when it is not finite.
  bool check_actuation(const Actuation& actuation, double dt_s);
  // Adds the implicit spring-damper torque t (N·m, > 0 increases the joint angle) of one joint,
  // as solved in the step, to the muscle bucket.
  void add_implicit_muscle_torque(int joint, double t);
  // Checks the state after a step; sets status_ and returns false when it diverged.
  bool check_state();
  static std::vector<Pose2> initial_poses(const Body& body, const InitialState& init);
  static std::vector<Twist2> initial_velocities(const Body& body, const InitialState& init);

  Body body_;
  Medium medium_;
  MechanicsOptions options_;
  double time_s_ = 0.0;
  MechanicsStatus status_;
  std::vector<Pose2> poses_;
  std::vector<Twist2> velocities_;
  std::vector<std::uint8_t> pinned_;
  std::vector<Vec2> pin_points_;
  ForceBuckets forces_;
  // Per link: muscle + water + ground of the step being taken (set by compute_applied_forces).
  std::vector<Wrench2> applied_;
  // cos θ, sin θ of every link at the start of the step (set by compute_applied_forces, or by
  // the backend before it).
  std::vector<double> cos_theta_, sin_theta_;
  StepObserver* observer_ = nullptr;
};

// Builds a simulation; throws std::invalid_argument on a bad medium, options or initial state
// (wrong joint-angle count, ...), naming the field.
std::unique_ptr<Mechanics> make_mechanics(Backend backend, const Body& body, const Medium& medium,
                                          const InitialState& init = {}, const MechanicsOptions& options = {});

}  // namespace animat::engine
