// The reference backend. Every link is a free planar body (x, y, θ); every joint and every pinned
// foot is a 2-row point constraint C(q) = 0 whose reactions are unknowns. The step is the same
// semi-implicit Euler as ODE's dWorldStep:
//   v* = v + dt M⁻¹ f,   solve (J M⁻¹ Jᵀ) Λ = −(erp/dt) C − J v*,   v' = v* + M⁻¹ Jᵀ Λ,   q' = q + dt v'
// i.e. velocity-level constraints with Baumgarte (ERP) feedback of the position error. The matrix
// J M⁻¹ Jᵀ has one 2×2 block per pair of constraints sharing a link. The constraints form a tree
// (the body is a tree of links), and eliminating them leaves-first (post-order from the head) is
// a perfect elimination order: no fill-in, so the block LDLᵀ solve is linear in the link count.
#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "backends.hpp"

namespace animat::engine::detail {
namespace {

using Mat2 = Eigen::Matrix2d;
using Vec2d = Eigen::Vector2d;
using Mat23 = Eigen::Matrix<double, 2, 3>;

struct Constraint {
  int body[2] = {-1, -1};   // link indices; body[1] = −1 for a foot pinned to the world
  Vec2 anchor[2];           // local anchor on each body
  Vec2 world_point;         // pin point (feet only)
  int joint = -1;           // Body joint index, or −1 for a foot
  int limb = -1;            // limb index for a foot
};

// Off-diagonal block of the constraint matrix between constraints i < k (positions in
// elimination order) and the link they share.
struct OffBlock {
  int i = 0, k = 0;
  int shared_body = -1;
  int side_i = 0, side_k = 0;  // which end of each constraint the shared body is
  Mat2 a = Mat2::Zero();
  Mat2 l = Mat2::Zero();  // L_ki = A_ki D_i⁻¹ (stored transposed as needed)
};

// An update A_kl −= A_ki D_i⁻¹ A_il that eliminating i causes (block indices, −1 = diagonal).
struct Update {
  int i = 0;
  int block_ki = 0;  // off block (i,k)
  int block_li = 0;  // off block (i,l)
  int target = -1;   // off block (k,l), or −1 for diagonal k == l
  int diag = -1;     // k when target is the diagonal
  bool k_first = true;  // whether target block is stored as (k,l) (true) or (l,k)
};

class ReferenceMechanics final : public Mechanics {
 public:
  ReferenceMechanics(const Body& body, const Medium& medium, const InitialState& init,
                     const MechanicsOptions& options)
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
    const auto n = poses_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Wrench2& f = applied_[i];
      const Twist2& v = velocities_[i];
      vstar_[i] = {v.vx_m_s + dt * inv_mass_[i] * f.fx_n, v.vy_m_s + dt * inv_mass_[i] * f.fy_n,
                   v.omega_rad_s + dt * inv_inertia_[i] * f.torque_nm};
      forces_.constraint[i] = Wrench2{};
    }
    solve_constraints(dt);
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
    diag_.assign(m, Mat2::Zero());
    diag_inv_.assign(m, Mat2::Zero());
    rhs_.assign(m, Vec2d::Zero());
    jac_.assign(m, {Mat23::Zero(), Mat23::Zero()});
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

  void solve_constraints(double dt) {
    const auto m = cons_.size();
    if (m == 0) return;
    const double bias = options_.erp / dt;
    const double cfm_over_dt = options_.cfm / dt;  // ODE's regularisation, same meaning
    // Jacobians, right-hand sides, diagonal blocks.
    for (std::size_t i = 0; i < m; ++i) {
      const Constraint& c = cons_[i];
      Vec2d err = Vec2d::Zero();
      Vec2d jv = Vec2d::Zero();
      diag_[i].setZero();
      for (int s = 0; s < 2; ++s) {
        const int b = c.body[s];
        if (b < 0) continue;
        const auto bi = static_cast<std::size_t>(b);
        const double sign = s == 0 ? 1.0 : -1.0;
        const double rx = cos_theta_[bi] * c.anchor[s].x - sin_theta_[bi] * c.anchor[s].y;
        const double ry = sin_theta_[bi] * c.anchor[s].x + cos_theta_[bi] * c.anchor[s].y;
        Mat23& jb = jac_[i][s];
        jb << sign, 0.0, -sign * ry, 0.0, sign, sign * rx;
        err += sign * Vec2d(poses_[bi].x_m + rx, poses_[bi].y_m + ry);
        const Twist2& v = vstar_[bi];
        jv += jb * Eigen::Vector3d(v.vx_m_s, v.vy_m_s, v.omega_rad_s);
        const Eigen::Vector3d minv(inv_mass_[bi], inv_mass_[bi], inv_inertia_[bi]);
        diag_[i].noalias() += jb * minv.asDiagonal() * jb.transpose();
      }
      if (c.body[1] < 0) err -= Vec2d(c.world_point.x, c.world_point.y);
      rhs_[i] = -bias * err - jv;
      diag_[i].diagonal().array() += cfm_over_dt;
    }
    for (OffBlock& o : off_) {
      const auto b = static_cast<std::size_t>(o.shared_body);
      const Eigen::Vector3d minv(inv_mass_[b], inv_mass_[b], inv_inertia_[b]);
      o.a.noalias() = jac_[o.i][o.side_i] * minv.asDiagonal() * jac_[o.k][o.side_k].transpose();  // A_ik
    }
    // Block LDLᵀ, leaves first. Updates are grouped by i in order, so D_i is final when used.
    std::size_t u = 0;
    for (std::size_t i = 0; i < m; ++i) {
      diag_inv_[i] = diag_[i].inverse();
      for (int bk : upper_[i]) off_[bk].l.noalias() = off_[bk].a.transpose() * diag_inv_[i];  // L_ki
      for (; u < updates_.size() && updates_[u].i == static_cast<int>(i); ++u) {
        const Update& up = updates_[u];
        const OffBlock& ki = off_[up.block_ki];
        const OffBlock& li = off_[up.block_li];
        // A_kl −= A_ki D_i⁻¹ A_il = L_ki A_il
        if (up.diag >= 0) {
          diag_[up.diag].noalias() -= ki.l * li.a;
        } else {
          off_[up.target].a.noalias() -= ki.l * li.a;
        }
      }
    }
    // Forward, diagonal, backward substitution in place on rhs_.
    for (std::size_t i = 0; i < m; ++i)
      for (int bk : upper_[i]) rhs_[off_[bk].k].noalias() -= off_[bk].l * rhs_[i];
    for (std::size_t i = 0; i < m; ++i) rhs_[i] = diag_inv_[i] * rhs_[i];
    for (std::size_t i = m; i-- > 0;)
      for (int bk : upper_[i]) rhs_[i].noalias() -= off_[bk].l.transpose() * rhs_[off_[bk].k];
    // Apply the impulses Λ; the constraint bucket is the mean reaction force Jᵀ Λ / dt.
    for (std::size_t i = 0; i < m; ++i) {
      const Constraint& c = cons_[i];
      for (int s = 0; s < 2; ++s) {
        const int b = c.body[s];
        if (b < 0) continue;
        const auto bi = static_cast<std::size_t>(b);
        const Eigen::Vector3d imp = jac_[i][s].transpose() * rhs_[i];
        vstar_[bi].vx_m_s += inv_mass_[bi] * imp.x();
        vstar_[bi].vy_m_s += inv_mass_[bi] * imp.y();
        vstar_[bi].omega_rad_s += inv_inertia_[bi] * imp.z();
        Wrench2& w = forces_.constraint[bi];
        w.fx_n += imp.x() / dt;
        w.fy_n += imp.y() / dt;
        w.torque_nm += imp.z() / dt;
      }
    }
  }

  std::vector<double> inv_mass_, inv_inertia_;
  std::vector<Twist2> vstar_;
  std::vector<std::vector<int>> children_;
  std::vector<Constraint> cons_;
  std::vector<Mat2> diag_, diag_inv_;
  std::vector<Vec2d> rhs_;
  std::vector<std::array<Mat23, 2>> jac_;
  std::vector<OffBlock> off_;
  std::vector<std::vector<int>> upper_;
  std::vector<Update> updates_;
};

}  // namespace

std::unique_ptr<Mechanics> make_reference_mechanics(const Body& body, const Medium& medium,
                                                    const InitialState& init,
                                                    const MechanicsOptions& options) {
  return std::make_unique<ReferenceMechanics>(body, medium, init, options);
}

}  // namespace animat::engine::detail
