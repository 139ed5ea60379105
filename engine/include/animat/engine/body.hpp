#pragma once
// The body model as plain data: a planar chain of rigid trunk links (0 = head) with optional
// limbs, built once from BodyParams and read-only afterwards (paper App. A). SI units throughout.
#include <string>
#include <vector>

#include "animat/engine/geometry.hpp"

namespace animat::engine {

// Ekeberg's muscle: T = α(M_L − M_R) − β(M_L + M_R + γ)Δφ − δ dΔφ/dt (paper App. A, muscle.hpp).
struct MuscleParams {
  double alpha_nm = 0.0;           // α, N·m per unit of MN output difference
  double beta_nm_per_rad = 0.0;    // β, N·m/rad per unit of (M_L + M_R + γ): stiffness
  double gamma = 0.0;              // γ, dimensionless tonic stiffness offset
  double delta_nms_per_rad = 0.0;  // δ, N·m·s/rad: damping
};

// Spinal-cord muscles, paper App. A [R,P]: α 3.0 N·mm, β 0.3 N·mm/rad, γ 10, δ 30 N·mm·ms/rad.
inline constexpr MuscleParams kTrunkMuscleDefaults{3.0e-3, 3.0e-4, 10.0, 3.0e-5};
// Limb flexor/extensor placeholder, paper App. A / 9.1 [I]: α 30 N·mm, β 0.3 N·mm/rad, γ 10,
// δ 300 N·mm·ms/rad.
inline constexpr MuscleParams kLimbMuscleDefaults{30.0e-3, 0.3e-3, 10.0, 300.0e-6};

struct TrunkParams {
  int link_count = 10;           // paper §4.1 [P]: 10 links, 9 joints
  double link_length_m = 0.030;  // paper §4.1 [P]: 30 mm
  double height_m = 0.030;       // paper §4.1 [P]: elliptic cross-section 30 mm high
  // Width of the elliptic cross-section per link, paper Table 2 (20.0 ×4, 17.2, 14.1, 11.0, 7.9,
  // 4.8, 1.7 mm). Size must equal link_count.
  std::vector<double> widths_m = {0.0200, 0.0200, 0.0200, 0.0200, 0.0172, 0.0141, 0.0110, 0.0079, 0.0048, 0.0017};
  // C⊥ per link, dimensionless, paper Table 2 [P]: 1. λ⊥ = ½ ρ_water C⊥ (length × height).
  std::vector<double> c_perp = std::vector<double>(10, 1.0);
  // λ∥ per link in N·s²/m², given directly (paper Table 2 [P] link 2 = 0.2; link 1 [I] 0.2: docs/reproduction.md,
  // "Speed and frequency").
  std::vector<double> lambda_par = {0.2, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
};

struct LimbParams {
  bool enabled = false;     // the lamprey has none; the salamander has four
  double length_m = 0.040;  // paper Table 2 [P, preferred candidate]: 40 mm
  double width_m = 0.010;   // paper Table 2 [P]: 10 mm, circular cross-section (height = width)
  double c_perp = 1.0;      // dimensionless [I]; λ⊥ = ½ ρ_water C⊥ (length × width) = 0.20
  double lambda_par = 0.0;  // N·s²/m², paper Table 2 table: 0.0
  int fore_joint = 0;       // trunk joint (0-based) of the forelimbs: paper §4.1 "1st joint" [E]
  int hind_joint = 3;       // trunk joint (0-based) of the hindlimbs: "4th joint" [E]
};

// The stance rule of paper App. A [E]: a limb is on the ground while its flexor MN output exceeds
// its extensor's, and its foot is then pinned. Both knobs default to the paper's rule.
struct FeetParams {
  bool pin = true;             // false: feet never pinned (an ablation: limbs push on nothing)
  double stance_margin = 0.0;  // stance needs flexor > extensor + margin (dimensionless MN output) [I]
};

struct BodyParams {
  TrunkParams trunk;
  LimbParams limbs;
  double density_kg_m3 = 1000.0;  // body density = water, paper §4.1 [E] (1 g/cm³)
  // Water density entering λ = ½ ρ C A (paper Table 2 [E]). It lives here, not in Medium, because
  // the drag coefficients λ are a property of the body table (Table 2) and are computed once.
  double water_density_kg_m3 = 1000.0;
  MuscleParams trunk_muscle = kTrunkMuscleDefaults;
  MuscleParams limb_muscle = kLimbMuscleDefaults;
  FeetParams feet;
};

enum class LinkKind { Trunk, Limb };
enum class Side { Left, Right };
enum class Girdle { Fore, Hind };

const char* to_string(LinkKind);
const char* to_string(Side);
const char* to_string(Girdle);

struct Link {
  LinkKind kind = LinkKind::Trunk;
  double length_m = 0.0;
  double width_m = 0.0;
  double height_m = 0.0;
  double mass_kg = 0.0;        // m = ρ π h w L / 4 (elliptic cylinder, paper §4.1)
  double inertia_kg_m2 = 0.0;  // about the vertical axis through the centre: m (L²/12 + w²/16)
  double lambda_perp = 0.0;    // N·s²/m², F⊥ = −λ⊥ v⊥|v⊥|
  double lambda_par = 0.0;     // N·s²/m², F∥ = −λ∥ v∥|v∥|
};

// A one-DOF revolute joint between links a and b at anchor points given in each link's local
// frame (local +x: towards the head for trunk links, from girdle to foot for limbs).
// Angle = sign·(θ_a − θ_b) − rest_angle_rad. A joint torque T acts as +sign·T on a, −sign·T on b,
// so a positive torque always increases the angle.
//  - trunk joint j: a = link j, b = link j+1, sign +1, rest 0: φ_j = θ_j − θ_{j+1}, > 0 bent left.
//  - limb joint: a = limb link, b = trunk link; sign +1 (left) / −1 (right), rest π/2. The angle is
//    0 with the limb perpendicular to the trunk, > 0 swung backwards (foot towards the tail) on
//    both sides, so flexor torque (α(M_flexor − M_extensor) > 0) is propulsive in stance.
struct Joint {
  int link_a = 0;
  int link_b = 0;
  Vec2 anchor_a_m;  // in link a's frame
  Vec2 anchor_b_m;  // in link b's frame
  double sign = 1.0;
  double rest_angle_rad = 0.0;
  bool is_limb = false;
};

struct Limb {
  int link = 0;   // index of the limb's link in Body::links
  int joint = 0;  // index of the limb's joint in Body::joints
  Side side = Side::Left;
  Girdle girdle = Girdle::Fore;
  int trunk_joint = 0;  // trunk joint at whose point the limb is attached
  int trunk_link = 0;   // trunk link carrying the girdle (= trunk_joint: the link in front)
};

// Links: trunk 0..n−1 (0 = head), then limbs in the order fore-left, fore-right, hind-left,
// hind-right. Joints: trunk 0..n−2, then one per limb in the same order.
struct Body {
  std::vector<Link> links;
  std::vector<Joint> joints;
  std::vector<Limb> limbs;
  int trunk_link_count = 0;
  int trunk_joint_count = 0;
  MuscleParams trunk_muscle;
  MuscleParams limb_muscle;
  FeetParams feet;

  const MuscleParams& muscle(int joint) const { return joints[joint].is_limb ? limb_muscle : trunk_muscle; }
  int link_count() const { return static_cast<int>(links.size()); }
  int joint_count() const { return static_cast<int>(joints.size()); }
  int limb_count() const { return static_cast<int>(limbs.size()); }
  double total_mass_kg() const;
};

// Masses, inertias and λ from geometry and density (paper §4.1-4.3). Throws
// ParameterError naming the field relative to BodyParams (e.g. "trunk.widths_m[3]") and its allowed range.
Body build_body(const BodyParams& params);

// The defaults above: the lamprey (no limbs) and the salamander (the same trunk plus four limbs).
BodyParams lamprey_body_params();
BodyParams salamander_body_params();

}  // namespace animat::engine
