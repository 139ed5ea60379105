// The reference backend. Every link is a free planar body (x, y, θ); every joint and every pinned
// foot is a 2-row point constraint C(q) = 0 whose reactions are unknowns. The step is the same
// semi-implicit Euler as ODE's dWorldStep:
//   v* = v + dt M⁻¹ f,   solve (J M⁻¹ Jᵀ) Λ = −(erp/dt) C − J v*,   v' = v* + M⁻¹ Jᵀ Λ,   q' = q + dt v'
// i.e. velocity-level constraints with Baumgarte (ERP) feedback of the position error. The matrix
// J M⁻¹ Jᵀ has one 2×2 block per pair of constraints sharing a link. The constraints form a tree
// (the body is a tree of links), and eliminating them leaves-first (post-order from the head) is
// a perfect elimination order: no fill-in, so the block LDLᵀ solve is linear in the link count.
// With an implicit joint spring-damper (Actuation's stiffness k and damping c) every joint gets a
// third, angular row J v = dΔφ/dt made soft exactly as ODE makes a joint stop soft: erp = dt k /
// (dt k + c), cfm = 1 / (dt k + c), which is backward Euler for T = −k Δφ − c dΔφ/dt (the ODE
// manual's "How do I make a spring"). The blocks are then 3 × 3; a foot's third row is a dummy.
#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "backends.hpp"

namespace animat::engine::detail {
namespace {

struct Constraint {
  int body[2] = {-1, -1};  // link indices; body[1] = −1 for a foot pinned to the world
  Vec2 anchor[2];          // local anchor on each body
  Vec2 world_point;        // pin point (feet only)
  int joint = -1;          // Body joint index, or −1 for a foot
  int limb = -1;           // limb index for a foot
};

// Off-diagonal block of the constraint matrix between constraints i < k (positions in
// elimination order) and the link they share.
struct OffBlock {
  int i = 0, k = 0;
  int shared_body = -1;
  int side_i = 0, side_k = 0;  // which end of each constraint the shared body is
};

// The numbers of the block solve with D rows per constraint (2: point constraints only; 3: joints
// with their angular spring-damper row).
template <int D>
struct Blocks {
  using Mat = Eigen::Matrix<double, D, D>;
  using Vec = Eigen::Matrix<double, D, 1>;
  using Jac = Eigen::Matrix<double, D, 3>;
  std::vector<Mat> diag, diag_inv;
  std::vector<Vec> rhs;
  std::vector<std::array<Jac, 2>> jac;
  std::vector<Mat> off_a, off_l;  // per off block: A_ik, and L_ki = A_ki D_i⁻¹ (stored transposed as needed)

  void resize(std::size_t constraints, std::size_t off_blocks) {
    diag.assign(constraints, Mat::Zero());
    diag_inv.assign(constraints, Mat::Zero());
    rhs.assign(constraints, Vec::Zero());
    jac.assign(constraints, {Jac::Zero(), Jac::Zero()});
    off_a.assign(off_blocks, Mat::Zero());
    off_l.assign(off_blocks, Mat::Zero());
  }
};

// An update A_kl −= A_ki D_i⁻¹ A_il that eliminating i causes (block indices, −1 = diagonal).
struct Update {
  int i = 0;
  int block_ki = 0;     // off block (i,k)
  int block_li = 0;     // off block (i,l)
  int target = -1;      // off block (k,l), or −1 for diagonal k == l
  int diag = -1;        // k when target is the diagonal
  bool k_first = true;  // whether target block is stored as (k,l) (true) or (l,k)
};

class ReferenceMechanics final : public Mechanics {
 public:
  ReferenceMechanics(const Body& body, const Medium& medium, const InitialState& init, const MechanicsOptions& options)
      : Mechanics(body, medium) {
    options_ = options;
    poses_ = initial_poses(body_, init);
    velocities_ = initial_velocities(body_, init);
    const auto n = body_.links.size();
    inv_mass_.resize(n);
    inv_inertia_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      inv_mass_[i] = 1.0 / body_.links[i].mass_kg;
      inv_inertia_[i] = 1.0 / body_.links[i].inertia_kg_m2;
    }
    vstar_.resize(n);
    children_.resize(n);
    for (std::size_t j = 0; j < body_.joints.size(); ++j) {
      const Joint& jt = body_.joints[j];
      // Trunk joints hang link j+1 (= b) below link j; limb joints hang the limb (= a) below
      // its trunk link.
      const int parent = jt.is_limb ? jt.link_b : jt.link_a;
      children_[parent].push_back(static_cast<int>(j));
    }
    build_structure();
    check_state();
  }

  Backend backend() const override { return Backend::Reference; }

  bool step(const Actuation& act, double dt) override {
    if (!check_actuation(act, dt)) return false;
    update_pins(act);
    compute_applied_forces(act);
    const bool spring = !act.stiffness_nm_per_rad.empty();
    const auto n = poses_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Wrench2& f = applied_[i];
      const Twist2& v = velocities_[i];
      vstar_[i] = {v.vx_m_s + dt * inv_mass_[i] * f.fx_n, v.vy_m_s + dt * inv_mass_[i] * f.fy_n,
                   v.omega_rad_s + dt * inv_inertia_[i] * f.torque_nm};
      forces_.constraint[i] = Wrench2{};
    }
    if (spring) {
      solve_constraints(dt, blocks3_, &act);
    } else {
      solve_constraints(dt, blocks2_, nullptr);
    }
    for (std::size_t i = 0; i < n; ++i) {
      velocities_[i] = vstar_[i];
      poses_[i].x_m += dt * vstar_[i].vx_m_s;
      poses_[i].y_m += dt * vstar_[i].vy_m_s;
      poses_[i].theta_rad += dt * vstar_[i].omega_rad_s;
    }
    time_s_ += dt;
    return check_state();
  }

 private:
  void update_pins(const Actuation& act) {
    if (!pins_feet(medium_)) return;
    bool changed = false;
    for (std::size_t k = 0; k < pinned_.size(); ++k) {
      const std::uint8_t want = act.stance[k] ? 1 : 0;
      if (want == pinned_[k]) continue;
      if (want) pin_points_[k] = foot_position(static_cast<int>(k));
      pinned_[k] = want;
      changed = true;
    }
    if (changed) build_structure();
  }

  // Elimination order (post-order from the head), blocks and the updates they cause. Rebuilt
  // only when a foot is pinned or released.
  void build_structure() {
    cons_.clear();
    visit(0);
    const auto m = cons_.size();
    off_.clear();
    upper_.assign(m, {});
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t k = i + 1; k < m; ++k) {
        for (int si = 0; si < 2; ++si) {
          for (int sk = 0; sk < 2; ++sk) {
            const int b = cons_[i].body[si];
            if (b >= 0 && b == cons_[k].body[sk]) {
              OffBlock o;
              o.i = static_cast<int>(i);
              o.k = static_cast<int>(k);
              o.shared_body = b;
              o.side_i = si;
              o.side_k = sk;
              upper_[i].push_back(static_cast<int>(off_.size()));
              off_.push_back(o);
            }
          }
        }
      }
    }
    // Symbolic elimination; the order is perfect, so every update lands on an existing block.
    updates_.clear();
    for (std::size_t i = 0; i < m; ++i) {
      for (int bk : upper_[i]) {
        for (int bl : upper_[i]) {
          const int k = off_[bk].k, l = off_[bl].k;
          if (k > l) continue;
          Update u;
          u.i = static_cast<int>(i);
          u.block_ki = bk;
          u.block_li = bl;
          if (k == l) {
            u.diag = k;
          } else {
            u.target = find_block(k, l);
          }
          updates_.push_back(u);
        }
      }
    }
    blocks2_.resize(m, off_.size());
    blocks3_.resize(m, off_.size());
  }

  int find_block(int k, int l) const {
    for (int b : upper_[k])
      if (off_[b].k == l) return b;
    // Not reachable for a tree of links (no fill-in); a cycle would need a general solver.
    throw std::logic_error("reference mechanics: constraint graph is not a tree");
  }

  void visit(int link) {
    for (std::size_t k = 0; k < body_.limbs.size(); ++k) {
      if (body_.limbs[k].link == link && pinned_[k]) {
        Constraint c;
        c.body[0] = link;
        c.anchor[0] = {body_.links[link].length_m / 2.0, 0.0};
        c.world_point = pin_points_[k];
        c.limb = static_cast<int>(k);
        cons_.push_back(c);
      }
    }
    for (int j : children_[link]) {
      const Joint& jt = body_.joints[j];
      visit(jt.is_limb ? jt.link_a : jt.link_b);
      Constraint c;
      c.body[0] = jt.link_a;
      c.body[1] = jt.link_b;
      c.anchor[0] = jt.anchor_a_m;
      c.anchor[1] = jt.anchor_b_m;
      c.joint = j;
      cons_.push_back(c);
    }
  }

  // act: the step's actuation when D == 3 (its stiffness and damping per joint), else nullptr.
  template <int D>
  void solve_constraints(double dt, Blocks<D>& bk, const Actuation* act) {
    const auto m = cons_.size();
    if (m == 0) return;
    using Vec = typename Blocks<D>::Vec;
    auto& diag = bk.diag;
    auto& diag_inv = bk.diag_inv;
    auto& rhs = bk.rhs;
    auto& jac = bk.jac;
    auto& off_a = bk.off_a;
    auto& off_l = bk.off_l;
    const double bias = options_.erp / dt;
    const double cfm_over_dt = options_.cfm / dt;  // ODE's regularisation, same meaning
    // Jacobians, right-hand sides, diagonal blocks.
    for (std::size_t i = 0; i < m; ++i) {
      const Constraint& c = cons_[i];
      Vec err = Vec::Zero();
      Vec jv = Vec::Zero();
      diag[i].setZero();
      // The angular row's softness (D == 3): 1 / (dt k + c), and k / (dt k + c) = erp / dt.
      double soft = 0.0, ang_bias = 0.0, ang_sign = 0.0;
      if constexpr (D == 3) {
        if (c.joint >= 0) {
          const auto j = static_cast<std::size_t>(c.joint);
          const double k = act->stiffness_nm_per_rad[j], d = act->damping_nms_per_rad[j];
          const double kc = dt * k + d;
          if (kc > 0.0) {
            soft = 1.0 / kc;
            ang_bias = k / kc;
            ang_sign = body_.joints[j].sign;
            err(2) = joint_angle(c.joint);
          }
        }
      }
      for (int s = 0; s < 2; ++s) {
        const int b = c.body[s];
        if (b < 0) continue;
        const auto bi = static_cast<std::size_t>(b);
        const double sign = s == 0 ? 1.0 : -1.0;
        const double rx = cos_theta_[bi] * c.anchor[s].x - sin_theta_[bi] * c.anchor[s].y;
        const double ry = sin_theta_[bi] * c.anchor[s].x + cos_theta_[bi] * c.anchor[s].y;
        auto& jb = jac[i][s];
        jb.template topRows<2>() << sign, 0.0, -sign * ry, 0.0, sign, sign * rx;
        // J v = dΔφ/dt with Δφ = sign_joint (θ_a − θ_b) − rest (Mechanics::joint_angle).
        if constexpr (D == 3) jb.row(2) << 0.0, 0.0, sign * ang_sign;
        err.template head<2>() += sign * Eigen::Vector2d(poses_[bi].x_m + rx, poses_[bi].y_m + ry);
        const Twist2& v = vstar_[bi];
        jv += jb * Eigen::Vector3d(v.vx_m_s, v.vy_m_s, v.omega_rad_s);
        const Eigen::Vector3d minv(inv_mass_[bi], inv_mass_[bi], inv_inertia_[bi]);
        diag[i].noalias() += jb * minv.asDiagonal() * jb.transpose();
      }
      if (c.body[1] < 0) err.template head<2>() -= Eigen::Vector2d(c.world_point.x, c.world_point.y);
      rhs[i].template head<2>() = -bias * err.template head<2>() - jv.template head<2>();
      diag[i].diagonal().template head<2>().array() += cfm_over_dt;
      if constexpr (D == 3) {
        if (soft > 0.0) {
          rhs[i](2) = -ang_bias * err(2) - jv(2);
          diag[i](2, 2) += soft / dt;
        } else {  // no angular row: a decoupled dummy with Λ = 0
          rhs[i](2) = 0.0;
          diag[i](2, 2) = 1.0;
        }
      }
    }
    for (std::size_t ob = 0; ob < off_.size(); ++ob) {
      const OffBlock& o = off_[ob];
      const auto b = static_cast<std::size_t>(o.shared_body);
      const Eigen::Vector3d minv(inv_mass_[b], inv_mass_[b], inv_inertia_[b]);
      off_a[ob].noalias() = jac[o.i][o.side_i] * minv.asDiagonal() * jac[o.k][o.side_k].transpose();  // A_ik
    }
    // Block LDLᵀ, leaves first. Updates are grouped by i in order, so D_i is final when used.
    std::size_t u = 0;
    for (std::size_t i = 0; i < m; ++i) {
      diag_inv[i] = diag[i].inverse();
      for (int b : upper_[i]) off_l[b].noalias() = off_a[b].transpose() * diag_inv[i];  // L_ki
      for (; u < updates_.size() && updates_[u].i == static_cast<int>(i); ++u) {
        const Update& up = updates_[u];
        // A_kl −= A_ki D_i⁻¹ A_il = L_ki A_il
        if (up.diag >= 0) {
          diag[up.diag].noalias() -= off_l[up.block_ki] * off_a[up.block_li];
        } else {
          off_a[up.target].noalias() -= off_l[up.block_ki] * off_a[up.block_li];
        }
      }
    }
    // Forward, diagonal, backward substitution in place on rhs.
    for (std::size_t i = 0; i < m; ++i)
      for (int b : upper_[i]) rhs[off_[b].k].noalias() -= off_l[b] * rhs[i];
    for (std::size_t i = 0; i < m; ++i) rhs[i] = diag_inv[i] * rhs[i];
    for (std::size_t i = m; i-- > 0;)
      for (int b : upper_[i]) rhs[i].noalias() -= off_l[b].transpose() * rhs[off_[b].k];
    // Apply the impulses Λ; the constraint bucket is the mean reaction force Jᵀ Λ / dt, the
    // angular row's torque Λ₃ / dt goes to the muscle bucket (it is the muscle's spring-damper).
    for (std::size_t i = 0; i < m; ++i) {
      const Constraint& c = cons_[i];
      for (int s = 0; s < 2; ++s) {
        const int b = c.body[s];
        if (b < 0) continue;
        const auto bi = static_cast<std::size_t>(b);
        const Eigen::Vector3d imp = jac[i][s].template topRows<2>().transpose() * rhs[i].template head<2>();
        vstar_[bi].vx_m_s += inv_mass_[bi] * imp.x();
        vstar_[bi].vy_m_s += inv_mass_[bi] * imp.y();
        vstar_[bi].omega_rad_s += inv_inertia_[bi] * imp.z();
        Wrench2& w = forces_.constraint[bi];
        w.fx_n += imp.x() / dt;
        w.fy_n += imp.y() / dt;
        w.torque_nm += imp.z() / dt;
        if constexpr (D == 3) vstar_[bi].omega_rad_s += inv_inertia_[bi] * jac[i][s](2, 2) * rhs[i](2);
      }
      if constexpr (D == 3) {
        if (c.joint >= 0) add_implicit_muscle_torque(c.joint, rhs[i](2) / dt);
      }
    }
  }

  std::vector<double> inv_mass_, inv_inertia_;
  std::vector<Twist2> vstar_;
  std::vector<std::vector<int>> children_;
  std::vector<Constraint> cons_;
  std::vector<OffBlock> off_;
  Blocks<2> blocks2_;
  Blocks<3> blocks3_;
  std::vector<std::vector<int>> upper_;
  std::vector<Update> updates_;
};

}  // namespace

std::unique_ptr<Mechanics> make_reference_mechanics(const Body& body, const Medium& medium, const InitialState& init,
                                                    const MechanicsOptions& options) {
  return std::make_unique<ReferenceMechanics>(body, medium, init, options);
}

}  // namespace animat::engine::detail
