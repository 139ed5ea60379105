#pragma once
// Ekeberg's leaky-integrator neuron unit (Ekeberg 1993): one unit stands for a population of similar
// neurons, its output u in [0, 1] a mean firing rate.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace animat::neural {

// EC is the stretch-sensitive edge cell.
enum class UnitType : std::uint8_t { EIN, CIN, LIN, MN, EC };
inline constexpr int kUnitTypes = 5;
inline constexpr std::array<UnitType, kUnitTypes> kAllUnitTypes{UnitType::EIN, UnitType::CIN, UnitType::LIN,
                                                                UnitType::MN, UnitType::EC};

enum class Side : std::uint8_t { Left, Right };
inline constexpr Side opposite(Side s) { return s == Side::Left ? Side::Right : Side::Left; }

std::string_view name(UnitType type);                                // "EIN", "CIN", "LIN", "MN", "EC"
std::string_view name(Side side);                                    // "left", "right"
std::optional<UnitType> unit_type_from_name(std::string_view name);  // case-insensitive

struct UnitParams {
  double threshold = 0.0;   // Θ, dimensionless (same scale as the summed synaptic input)
  double gain = 1.0;        // Γ, dimensionless
  double tau_d_s = 0.02;    // τ_D, s: time constant of ξ+ and ξ−
  double adaptation = 0.0;  // μ, dimensionless: weight of ϑ in the output
  double tau_a_s = 0.2;     // τ_A, s: time constant of ϑ (irrelevant when μ = 0)
};

// Per-type parameters, keyed by the model's names.
struct UnitTable {
  std::array<UnitParams, kUnitTypes> by_type{};
  UnitParams& operator[](UnitType t) { return by_type[static_cast<int>(t)]; }
  const UnitParams& operator[](UnitType t) const { return by_type[static_cast<int>(t)]; }
  // Ekeberg 1993 [R+S]; EC is the placeholder of Ekeberg 1993/2.5 [I].
  static UnitTable ekeberg();
};

// u = max(0, 1 − exp((Θ − ξ+)·Γ) − ξ− − μ·ϑ). The one place this transfer function is written
// for scalar use; the network's vectorised loop must agree with it.
double unit_output(const UnitParams& p, double xi_exc, double xi_inh, double adaptation);

// The exp of the network's vectorised loop (Cody–Waite reduction + degree-11 polynomial, within
// 2 ulp of std::exp on [−708, 709]; the argument is clamped to that interval). Exposed so tests
// can check its accuracy; unit_output uses std::exp.
double network_exp(double x);

}  // namespace animat::neural
