#include "animat/engine/body.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "animat/engine/parameter_error.hpp"

namespace animat::engine {
namespace {

// Fields are named relative to BodyParams; scenes maps them to its keys.
[[noreturn]] void bad(const std::string& field, double value, const std::string& allowed) {
  std::ostringstream os;
  os << "= " << value << " is out of range (allowed: " << allowed << ")";
  throw ParameterError("body", field, os.str());
}
[[noreturn]] void bad_size(const std::string& field, std::size_t size, std::size_t links) {
  throw ParameterError(
      "body", field, "has " + std::to_string(size) + " entries (allowed: one per link: " + std::to_string(links) + ")");
}

void require_positive(const std::string& field, double v) {
  if (!(std::isfinite(v) && v > 0.0)) bad(field, v, "finite, > 0");
}
void require_non_negative(const std::string& field, double v) {
  if (!(std::isfinite(v) && v >= 0.0)) bad(field, v, "finite, >= 0");
}

std::string indexed(const char* field, std::size_t i) { return std::string(field) + "[" + std::to_string(i) + "]"; }

void validate_muscle(const std::string& prefix, const MuscleParams& m) {
  require_non_negative(prefix + ".alpha_nm", m.alpha_nm);
  require_non_negative(prefix + ".beta_nm_per_rad", m.beta_nm_per_rad);
  require_non_negative(prefix + ".gamma", m.gamma);
  require_non_negative(prefix + ".delta_nms_per_rad", m.delta_nms_per_rad);
}

// Elliptic cylinder of length L, cross-section axes w (across) and h (vertical), paper §4.1.
Link make_link(LinkKind kind, double length, double width, double height, double density, double water_density,
               double c_perp, double lambda_par) {
  Link l;
  l.kind = kind;
  l.length_m = length;
  l.width_m = width;
  l.height_m = height;
  l.mass_kg = density * std::numbers::pi * height * width * length / 4.0;
  l.inertia_kg_m2 = l.mass_kg * (length * length / 12.0 + width * width / 16.0);
  // λ = ½ ρ C A with A the side area (length × height) that meets perpendicular flow (4.2 [E]).
  l.lambda_perp = 0.5 * water_density * c_perp * length * height;
  l.lambda_par = lambda_par;
  return l;
}

}  // namespace

const char* to_string(LinkKind k) { return k == LinkKind::Trunk ? "trunk" : "limb"; }
const char* to_string(Side s) { return s == Side::Left ? "left" : "right"; }
const char* to_string(Girdle g) { return g == Girdle::Fore ? "fore" : "hind"; }

double Body::total_mass_kg() const {
  double m = 0.0;
  for (const Link& l : links) m += l.mass_kg;
  return m;
}

Body build_body(const BodyParams& p) {
  const TrunkParams& t = p.trunk;
  if (t.link_count < 1 || t.link_count > 100) bad("trunk.link_count", t.link_count, "integer 1..100");
  const auto n = static_cast<std::size_t>(t.link_count);
  require_positive("trunk.link_length_m", t.link_length_m);
  require_positive("trunk.height_m", t.height_m);
  require_positive("density_kg_m3", p.density_kg_m3);
  require_non_negative("water_density_kg_m3", p.water_density_kg_m3);
  if (t.widths_m.size() != n) bad_size("trunk.widths_m", t.widths_m.size(), n);
  if (t.c_perp.size() != n) bad_size("trunk.c_perp", t.c_perp.size(), n);
  if (t.lambda_par.size() != n) bad_size("trunk.lambda_par", t.lambda_par.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    require_positive(indexed("trunk.widths_m", i), t.widths_m[i]);
    require_non_negative(indexed("trunk.c_perp", i), t.c_perp[i]);
    require_non_negative(indexed("trunk.lambda_par", i), t.lambda_par[i]);
  }
  validate_muscle("trunk_muscle", p.trunk_muscle);

  Body b;
  b.trunk_link_count = t.link_count;
  b.trunk_joint_count = t.link_count - 1;
  b.trunk_muscle = p.trunk_muscle;
  b.limb_muscle = p.limb_muscle;
  if (!(std::isfinite(p.feet.stance_margin) && p.feet.stance_margin >= 0.0))
    bad("feet.stance_margin", p.feet.stance_margin, "finite, >= 0");
  b.feet = p.feet;
  for (std::size_t i = 0; i < n; ++i)
    b.links.push_back(make_link(LinkKind::Trunk, t.link_length_m, t.widths_m[i], t.height_m, p.density_kg_m3,
                                p.water_density_kg_m3, t.c_perp[i], t.lambda_par[i]));
  const double half = t.link_length_m / 2.0;
  for (int j = 0; j < b.trunk_joint_count; ++j) {
    Joint jt;
    jt.link_a = j;
    jt.link_b = j + 1;
    jt.anchor_a_m = {-half, 0.0};  // tail end of the link in front
    jt.anchor_b_m = {half, 0.0};   // head end of the link behind
    b.joints.push_back(jt);
  }

  const LimbParams& lp = p.limbs;
  if (lp.enabled) {
    require_positive("limbs.length_m", lp.length_m);
    require_positive("limbs.width_m", lp.width_m);
    require_non_negative("limbs.c_perp", lp.c_perp);
    require_non_negative("limbs.lambda_par", lp.lambda_par);
    validate_muscle("limb_muscle", p.limb_muscle);
    const double max_joint = b.trunk_joint_count - 1;
    if (lp.fore_joint < 0 || lp.fore_joint > max_joint)
      bad("limbs.fore_joint", lp.fore_joint, "0.." + std::to_string(b.trunk_joint_count - 1));
    if (lp.hind_joint < 0 || lp.hind_joint > max_joint)
      bad("limbs.hind_joint", lp.hind_joint, "0.." + std::to_string(b.trunk_joint_count - 1));
    const Girdle girdles[2] = {Girdle::Fore, Girdle::Hind};
    const Side sides[2] = {Side::Left, Side::Right};
    for (Girdle g : girdles) {
      for (Side s : sides) {
        Limb limb;
        limb.girdle = g;
        limb.side = s;
        limb.trunk_joint = g == Girdle::Fore ? lp.fore_joint : lp.hind_joint;
        limb.trunk_link = limb.trunk_joint;
        limb.link = b.link_count();
        // A limb is a circular cylinder: its height equals its width (paper Table 2).
        b.links.push_back(make_link(LinkKind::Limb, lp.length_m, lp.width_m, lp.width_m, p.density_kg_m3,
                                    p.water_density_kg_m3, lp.c_perp, lp.lambda_par));
        Joint jt;
        jt.link_a = limb.link;
        jt.link_b = limb.trunk_link;
        jt.anchor_a_m = {-lp.length_m / 2.0, 0.0};  // girdle end of the limb
        jt.anchor_b_m = {-half, 0.0};               // the trunk joint's point on its front link
        jt.sign = s == Side::Left ? 1.0 : -1.0;
        jt.rest_angle_rad = std::numbers::pi / 2.0;
        jt.is_limb = true;
        limb.joint = b.joint_count();
        b.joints.push_back(jt);
        b.limbs.push_back(limb);
      }
    }
  }
  return b;
}

BodyParams lamprey_body_params() { return BodyParams{}; }

BodyParams salamander_body_params() {
  BodyParams p;
  p.limbs.enabled = true;
  return p;
}

}  // namespace animat::engine
