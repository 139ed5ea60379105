// The ODE backend (docs/model-mechanics.md, "ODE backend"). dWorldStep (not QuickStep,
// whose process-wide random constraint reordering breaks determinism), one self-threaded
// threading implementation per world (two threads stepping worlds with ODE's default one abort
// inside ODE), dInitODE2 once per process and per-thread ODE data on every stepping thread.
#include <ode/ode.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "backends.hpp"

namespace animat::engine::detail {
namespace {

// ODE's per-thread data, allocated on a thread's first use and released when the thread ends
// (evaluator pools may start many threads over a run).
struct OdeThreadData {
  OdeThreadData() { dAllocateODEDataForThread(dAllocateMaskAll); }
  ~OdeThreadData() { dCleanupODEAllDataForThread(); }
};

// ODE reports an internal error (a failed assertion, e.g. a degenerate mass or quaternion) by
// calling its error or debug handler and then abort()ing the process if the handler returns.
// Ours throws instead, so the failure unwinds out of ODE to the step or construction that
// caused it and becomes one run's failure with ODE's message, not the end of the process.
struct OdeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void throw_ode_error(int number, const char* format, va_list args) {
  char text[512];
  std::vsnprintf(text, sizeof text, format, args);
  throw OdeError("ODE internal error " + std::to_string(number) + ": " + text);
}

// An ODE error inside dWorldStep unwinds out of a job of the world's threading implementation,
// leaving that job and its dependants on the implementation's job list. ODE offers no call that
// drains the list, and freeing the implementation then fails ODE's own assertion that the list is
// empty. So an interrupted implementation is kept here, owned and reachable (about 66 KB each,
// one per ODE error in a step), while its world, bodies and joints are freed as usual.
void keep_interrupted_threading(dThreadingImplementationID impl) {
  static std::mutex mutex;
  static auto* kept = new std::vector<dThreadingImplementationID>;  // outlives every world
  std::lock_guard lock(mutex);
  kept->push_back(impl);
}

void ensure_ode_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    dSetErrorHandler(throw_ode_error);
    dSetDebugHandler(throw_ode_error);
    dInitODE2(0);
  });
  thread_local OdeThreadData data;
  (void)data;
}

// To [−π, π]. The heading change over one step is far below π, so the remainder (a libm call)
// is almost never needed; for |a| ≤ π it would return a unchanged.
double wrap(double a) {
  constexpr double pi = std::numbers::pi;
  return (a > pi || a < -pi) ? std::remainder(a, 2.0 * pi) : a;
}

class OdeMechanics final : public Mechanics {
 public:
  OdeMechanics(const Body& body, const Medium& medium, const InitialState& init, const MechanicsOptions& options)
      : Mechanics(body, medium) {
    options_ = options;
    ensure_ode_thread();
    poses_ = initial_poses(body_, init);
    velocities_ = initial_velocities(body_, init);
    try {
      build();
    } catch (const OdeError& e) {
      failed_ = true;
      throw std::invalid_argument(std::string("mechanics: ODE cannot build this body (") + e.what() + ")");
    }
    check_state();
  }

  ~OdeMechanics() override { destroy(); }

  Backend backend() const override { return Backend::Ode; }
  double out_of_plane_drift() const override { return max_out_of_plane_; }

  bool step(const Actuation& act, double dt) override {
    if (!check_actuation(act, dt)) return false;
    ensure_ode_thread();
    int pinned = 0;
    try {
      update_pins(act);
      pinned = observer_ ? static_cast<int>(std::count(pinned_.begin(), pinned_.end(), 1)) : 0;
      if (observer_) observer_->after(StepPart::Pins, pinned);
      compute_applied_forces(act, /*orientation_cached=*/true);
      const bool spring = !act.stiffness_nm_per_rad.empty();
      if (spring) set_springs(act, dt);
      const auto n = bodies_.size();
      // Forces accumulate in ODE until the step clears them: each source is added exactly once.
      for (std::size_t i = 0; i < n; ++i) {
        const Wrench2& f = applied_[i];
        dBodyAddForce(bodies_[i], f.fx_n, f.fy_n, 0.0);
        dBodyAddTorque(bodies_[i], 0.0, 0.0, f.torque_nm);
      }
      if (observer_) observer_->after(StepPart::Forces, pinned);
      dWorldStep(world_, dt);
      if (observer_) observer_->after(StepPart::Solve, pinned);
      time_s_ += dt;
      read_state();
      if (spring) {
        for (std::size_t j = 0; j < springs_.size(); ++j) {
          if (spring_on_[j])
            add_implicit_muscle_torque(static_cast<int>(j), body_.joints[j].sign * spring_feedback_[j].t1[2]);
        }
      }
    } catch (const OdeError& e) {
      // The run ends here like a diverged one: its state is no longer meaningful.
      failed_ = true;
      step_failed_ = true;
      status_ = {true, std::string(e.what()) + " at t = " + std::to_string(time_s_) + " s", time_s_};
      return false;
    }
    const bool ok = check_state();
    if (observer_) observer_->after(StepPart::Read, pinned);
    return ok;
  }

 private:
  void build() {
    world_ = dWorldCreate();
    dWorldSetGravity(world_, 0.0, 0.0, 0.0);  // horizontal plane; friction is computed by us
    dWorldSetERP(world_, options_.erp);
    dWorldSetCFM(world_, options_.cfm);
    threading_ = dThreadingAllocateSelfThreadedImplementation();
    dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_), threading_);
    const auto n = body_.links.size();
    bodies_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Link& k = body_.links[i];
      dBodyID b = dBodyCreate(world_);
      dMass m;
      // Principal moments of the elliptic cylinder; only I_zz (the model's I) matters in the plane,
      // the other two just have to be a valid inertia tensor.
      const double ixx = k.mass_kg * (k.width_m * k.width_m + k.height_m * k.height_m) / 16.0;
      const double iyy = k.mass_kg * (k.length_m * k.length_m / 12.0 + k.height_m * k.height_m / 16.0);
      dMassSetParameters(&m, k.mass_kg, 0, 0, 0, ixx, iyy, k.inertia_kg_m2, 0, 0, 0);
      dBodySetMass(b, &m);
      // Exact rotation by ω dt (the reference integrates θ += ω dt the same way).
      dBodySetFiniteRotationMode(b, 1);
      // ω stays along z, a principal axis, so the gyroscopic torque ω × Iω is 0; ODE's implicit
      // evaluation of it (a 3 × 3 inversion per body and step) would only add round-off.
      dBodySetGyroscopicMode(b, 0);
      bodies_[i] = b;
      set_body_state(i);
      cache_orientation(i, dBodyGetQuaternion(b));
    }
    const auto scheme = options_.ode_scheme;
    feedback_.resize(body_.joints.size() + body_.limbs.size());
    for (std::size_t j = 0; j < body_.joints.size(); ++j) {
      const Joint& jt = body_.joints[j];
      const Pose2& pa = poses_[jt.link_a];
      const double c = std::cos(pa.theta_rad), s = std::sin(pa.theta_rad);
      const double ax = pa.x_m + c * jt.anchor_a_m.x - s * jt.anchor_a_m.y;
      const double ay = pa.y_m + s * jt.anchor_a_m.x + c * jt.anchor_a_m.y;
      dJointID id;
      if (scheme == OdePlanarScheme::BallProjected) {
        id = dJointCreateBall(world_, nullptr);
        dJointAttach(id, bodies_[jt.link_a], bodies_[jt.link_b]);
        dJointSetBallAnchor(id, ax, ay, 0.0);
      } else {
        id = dJointCreateHinge(world_, nullptr);
        dJointAttach(id, bodies_[jt.link_a], bodies_[jt.link_b]);
        dJointSetHingeAnchor(id, ax, ay, 0.0);
        dJointSetHingeAxis(id, 0.0, 0.0, 1.0);
      }
      dJointSetFeedback(id, &feedback_[j]);
      joints_.push_back(id);
    }
    if (scheme == OdePlanarScheme::HingeRootPlane2D || scheme == OdePlanarScheme::HingePlane2DEach) {
      const std::size_t count = scheme == OdePlanarScheme::HingeRootPlane2D ? 1 : n;
      for (std::size_t i = 0; i < count; ++i) {
        dJointID p = dJointCreatePlane2D(world_, nullptr);
        dJointAttach(p, bodies_[i], nullptr);
      }
    }
    projected_ = scheme == OdePlanarScheme::HingeRootPlane2D ? 1 : n;
    pins_.assign(body_.limbs.size(), nullptr);
  }

  void destroy() {
    ensure_ode_thread();
    if (world_) dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
    if (threading_) {
      if (step_failed_)
        keep_interrupted_threading(threading_);
      else
        dThreadingFreeImplementation(threading_);
    }
    if (world_) dWorldDestroy(world_);  // destroys its bodies and joints
    world_ = nullptr;
    threading_ = nullptr;
  }

  void set_body_state(std::size_t i) {
    const Pose2& p = poses_[i];
    const Twist2& v = velocities_[i];
    dBodySetPosition(bodies_[i], p.x_m, p.y_m, 0.0);
    dQuaternion q = {std::cos(p.theta_rad / 2.0), 0.0, 0.0, std::sin(p.theta_rad / 2.0)};
    dBodySetQuaternion(bodies_[i], q);
    dBodySetLinearVel(bodies_[i], v.vx_m_s, v.vy_m_s, 0.0);
    dBodySetAngularVel(bodies_[i], 0.0, 0.0, v.omega_rad_s);
  }

  // cos θ = q0² − q3², sin θ = 2 q0 q3 for the unit quaternion (q0, 0, 0, q3) of a rotation by
  // θ about z (either sign of q). ODE renormalises q every step, so these equal libm's cos and
  // sin of the read-back angle to round-off, without two libm calls per link.
  void cache_orientation(std::size_t i, const dReal* q) {
    cos_theta_[i] = q[0] * q[0] - q[3] * q[3];
    sin_theta_[i] = 2.0 * q[0] * q[3];
  }

  void read_state() {
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      dBodyID b = bodies_[i];
      const dReal* p = dBodyGetPosition(b);
      const dReal* q = dBodyGetQuaternion(b);
      const dReal* v = dBodyGetLinearVel(b);
      const dReal* w = dBodyGetAngularVel(b);
      const double theta = 2.0 * std::atan2(q[3], q[0]);
      cache_orientation(i, q);
      Pose2& pose = poses_[i];
      pose.theta_rad += wrap(theta - pose.theta_rad);  // keep heading continuous
      pose.x_m = p[0];
      pose.y_m = p[1];
      velocities_[i] = {v[0], v[1], w[2]};
      max_out_of_plane_ = std::max({max_out_of_plane_, std::abs(p[2]), std::abs(q[1]), std::abs(q[2])});
      // Planar forces on a planar state keep z, v_z, ω_x, ω_y and the quaternion's x, y parts
      // exactly 0 through dWorldStep (every out-of-plane term is a product with an exact 0), so
      // the projection is skipped when there is nothing to remove: it would only rebuild the
      // same quaternion through atan2/cos/sin round-off, and dBodySetQuaternion is dear.
      const bool planar = p[2] == 0.0 && v[2] == 0.0 && w[0] == 0.0 && w[1] == 0.0 && q[1] == 0.0 && q[2] == 0.0;
      if (i < projected_ && !planar && std::isfinite(theta)) {
        // Project back onto the plane (ODE's Plane2D demo does this for the rotation).
        dBodySetPosition(b, p[0], p[1], 0.0);
        dBodySetLinearVel(b, v[0], v[1], 0.0);
        dBodySetAngularVel(b, 0.0, 0.0, w[2]);
        dQuaternion qz = {std::cos(theta / 2.0), 0.0, 0.0, std::sin(theta / 2.0)};
        dBodySetQuaternion(b, qz);
        cache_orientation(i, dBodyGetQuaternion(b));
      }
    }
    for (auto& c : forces_.constraint) c = Wrench2{};
    auto add = [&](int link, const dReal* f, const dReal* t) {
      Wrench2& c = forces_.constraint[link];
      c.fx_n += f[0];
      c.fy_n += f[1];
      c.torque_nm += t[2];
    };
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      add(body_.joints[j].link_a, feedback_[j].f1, feedback_[j].t1);
      add(body_.joints[j].link_b, feedback_[j].f2, feedback_[j].t2);
    }
    for (std::size_t k = 0; k < pins_.size(); ++k) {
      if (!pins_[k]) continue;
      const dJointFeedback& f = feedback_[joints_.size() + k];
      add(body_.limbs[k].link, f.f1, f.t1);
    }
  }

  // The implicit joint spring-damper (Actuation): per joint a one-axis AMotor about z whose stop
  // sits at Δφ = 0 with lo = hi, which ODE treats as a two-sided soft row J v = dΔφ/dt (its
  // joint.cpp addLimot): rhs −(erp/dt) err, cfm on the diagonal. With erp = dt k / (dt k + c) and
  // cfm = 1 / (dt k + c) that row is backward Euler for T = −k Δφ − c dΔφ/dt (ODE manual, "How
  // do I make a spring"), the reference backend's discretisation. The motors are made on the
  // first such step, so runs without them keep ODE's exact joint set.
  void set_springs(const Actuation& act, double dt) {
    const auto nj = body_.joints.size();
    if (springs_.empty()) {
      springs_.resize(nj);
      spring_on_.assign(nj, 0);
      spring_feedback_.resize(nj);
      for (std::size_t j = 0; j < nj; ++j) {
        const Joint& jt = body_.joints[j];
        dJointID id = dJointCreateAMotor(world_, nullptr);
        dJointAttach(id, bodies_[jt.link_a], bodies_[jt.link_b]);
        dJointSetAMotorMode(id, dAMotorUser);
        dJointSetAMotorNumAxes(id, 1);
        dJointSetAMotorAxis(id, 0, 0, 0.0, 0.0, 1.0);  // world z (rel 0)
        dJointSetAMotorParam(id, dParamFMax, 0.0);     // never powered: the stop alone acts
        dJointSetFeedback(id, &spring_feedback_[j]);
        springs_[j] = id;
      }
    }
    for (std::size_t j = 0; j < nj; ++j) {
      const double k = act.stiffness_nm_per_rad[j], c = act.damping_nms_per_rad[j];
      const double kc = dt * k + c;
      dJointID id = springs_[j];
      const std::uint8_t on = kc > 0.0 ? 1 : 0;
      if (on != spring_on_[j]) {
        // lo = hi = 0 makes the stop two-sided and always active; ±∞ switches it off.
        dJointSetAMotorParam(id, dParamLoStop, on ? 0.0 : -dInfinity);
        dJointSetAMotorParam(id, dParamHiStop, on ? 0.0 : dInfinity);
        spring_on_[j] = on;
      }
      if (!on) continue;
      // The AMotor's row is J v = ω_a − ω_b (body 1 minus body 2 about its axis), i.e.
      // sign · dΔφ/dt, so its angle is sign · Δφ.
      const Joint& jt = body_.joints[j];
      dJointSetAMotorAngle(id, 0, jt.sign * joint_angle(static_cast<int>(j)));
      dJointSetAMotorParam(id, dParamStopERP, dt * k / kc);
      dJointSetAMotorParam(id, dParamStopCFM, 1.0 / kc);
    }
  }

  void update_pins(const Actuation& act) {
    if (!pins_feet(medium_)) return;
    for (std::size_t k = 0; k < pins_.size(); ++k) {
      const std::uint8_t want = act.stance[k] ? 1 : 0;
      if (want == pinned_[k]) continue;
      if (want) {
        const Vec2 foot = foot_position(static_cast<int>(k));
        pin_points_[k] = foot;
        // A ball joint to the static world at the foot: the limb still turns about the foot.
        dJointID id = dJointCreateBall(world_, nullptr);
        dJointAttach(id, bodies_[body_.limbs[k].link], nullptr);
        dJointSetBallAnchor(id, foot.x, foot.y, 0.0);
        dJointSetFeedback(id, &feedback_[joints_.size() + k]);
        pins_[k] = id;
      } else {
        dJointDestroy(pins_[k]);
        pins_[k] = nullptr;
      }
      pinned_[k] = want;
    }
  }

  dWorldID world_ = nullptr;
  dThreadingImplementationID threading_ = nullptr;
  std::vector<dBodyID> bodies_;
  std::vector<dJointID> joints_;
  std::vector<dJointID> pins_;
  std::vector<dJointFeedback> feedback_;  // sized once: ODE keeps pointers into it
  std::vector<dJointID> springs_;         // implicit spring-dampers, one per joint (set_springs)
  std::vector<std::uint8_t> spring_on_;
  std::vector<dJointFeedback> spring_feedback_;  // sized once, as feedback_
  std::size_t projected_ = 0;
  double max_out_of_plane_ = 0.0;
  bool failed_ = false;       // an ODE error interrupted a call: the world is not to be touched again
  bool step_failed_ = false;  // ... and it was a step: threading_ cannot be freed
};

}  // namespace

std::unique_ptr<Mechanics> make_ode_mechanics(const Body& body, const Medium& medium, const InitialState& init,
                                              const MechanicsOptions& options) {
  return std::make_unique<OdeMechanics>(body, medium, init, options);
}

}  // namespace animat::engine::detail

namespace animat::engine {
namespace {
// A Body may be built by hand; the backends rely on these properties.
void validate_body(const Body& body) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("mechanics: body " + what); };
  if (body.links.empty()) fail("has no links");
  const int n = body.link_count();
  for (int i = 0; i < n; ++i) {
    const Link& l = body.links[i];
    if (!(std::isfinite(l.mass_kg) && l.mass_kg > 0.0 && std::isfinite(l.inertia_kg_m2) && l.inertia_kg_m2 > 0.0 &&
          std::isfinite(l.length_m) && l.length_m > 0.0 && std::isfinite(l.lambda_perp) && l.lambda_perp >= 0.0 &&
          std::isfinite(l.lambda_par) && l.lambda_par >= 0.0))
      fail("link " + std::to_string(i) + " needs finite mass, inertia, length > 0 and λ >= 0");
  }
  if (body.joint_count() != n - 1) fail("must be a tree: links − 1 joints");
  for (int j = 0; j < body.joint_count(); ++j) {
    const Joint& jt = body.joints[j];
    if (jt.link_a < 0 || jt.link_a >= n || jt.link_b < 0 || jt.link_b >= n || jt.link_a == jt.link_b)
      fail("joint " + std::to_string(j) + " links out of range");
  }
  for (int k = 0; k < body.limb_count(); ++k) {
    const Limb& limb = body.limbs[k];
    if (limb.link < 0 || limb.link >= n || limb.joint < 0 || limb.joint >= body.joint_count())
      fail("limb " + std::to_string(k) + " link or joint out of range");
  }
}
}  // namespace

std::unique_ptr<Mechanics> make_mechanics(Backend backend, const Body& body, const Medium& medium,
                                          const InitialState& init, const MechanicsOptions& options) {
  if (!(std::isfinite(options.erp) && options.erp >= 0.0 && options.erp <= 1.0))
    throw std::invalid_argument("mechanics: options.erp must be in [0, 1]");
  if (!(options.max_speed_m_s > 0.0) || !(options.max_angular_speed_rad_s > 0.0))
    throw std::invalid_argument("mechanics: options.max_speed_m_s and max_angular_speed_rad_s must be > 0");
  if (!(std::isfinite(options.cfm) && options.cfm >= 0.0))
    throw std::invalid_argument("mechanics: options.cfm must be finite and >= 0");
  validate_body(body);
  return backend == Backend::Ode ? detail::make_ode_mechanics(body, medium, init, options)
                                 : detail::make_reference_mechanics(body, medium, init, options);
}

}  // namespace animat::engine
