#include "animat/neural/neuron.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "vec_exp.hpp"

namespace animat::neural {

std::string_view name(UnitType type) {
  switch (type) {
    case UnitType::EIN:
      return "EIN";
    case UnitType::CIN:
      return "CIN";
    case UnitType::LIN:
      return "LIN";
    case UnitType::MN:
      return "MN";
    case UnitType::EC:
      return "EC";
  }
  return "?";
}

std::string_view name(Side side) { return side == Side::Left ? "left" : "right"; }

std::optional<UnitType> unit_type_from_name(std::string_view text) {
  for (UnitType t : kAllUnitTypes) {
    const std::string_view n = name(t);
    if (n.size() != text.size()) continue;
    bool same = true;
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (std::toupper(static_cast<unsigned char>(text[i])) != n[i]) same = false;
    }
    if (same) return t;
  }
  return std::nullopt;
}

UnitTable UnitTable::ekeberg() {
  UnitTable t;
  // Ekeberg 1993 [R+S]; time constants converted from ms once, here.
  t[UnitType::EIN] = UnitParams{-0.2, 1.8, 0.030 /* 30 ms */, 0.3, 0.400 /* 400 ms */};
  t[UnitType::CIN] = UnitParams{0.5, 1.0, 0.020 /* 20 ms */, 0.3, 0.200 /* 200 ms */};
  // LIN and MN do not adapt (μ = 0); τ_A is then irrelevant and set to a harmless 200 ms.
  t[UnitType::LIN] = UnitParams{8.0, 0.5, 0.050 /* 50 ms */, 0.0, 0.200};
  t[UnitType::MN] = UnitParams{0.1, 0.3, 0.020 /* 20 ms */, 0.0, 0.200};
  // Edge cell: not recovered; the placeholder of Ekeberg 1993/2.5 [I]: Θ = 0, Γ = 1, τ_D = 20 ms, μ = 0.
  t[UnitType::EC] = UnitParams{0.0, 1.0, 0.020 /* 20 ms */, 0.0, 0.200};
  return t;
}

double unit_output(const UnitParams& p, double xi_exc, double xi_inh, double adaptation) {
  const double u = 1.0 - std::exp((p.threshold - xi_exc) * p.gain) - xi_inh - p.adaptation * adaptation;
  return u > 0.0 ? u : 0.0;
}

double network_exp(double x) { return detail::vec_exp(x); }

}  // namespace animat::neural
