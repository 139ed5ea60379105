#include "animat/neural/cpg.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "animat/neural/parameter_error.hpp"

namespace animat::neural {

namespace {

bool is_segment_type(UnitType t) { return t != UnitType::EC; }

int side_index(Side s) { return s == Side::Left ? 0 : 1; }
int type_index(UnitType t) { return static_cast<int>(t); }

}  // namespace

std::vector<SegmentConnection> CpgParams::ekeberg_connections() {
  // Weights: paper §2 [R+S]. Extents: paper §2 [I] (EIN, LIN 5 rostral / 5 caudal;
  // CIN 1 rostral / 10 caudal; MN has no outgoing connections).
  constexpr int kEinRostral = 5, kEinCaudal = 5;
  constexpr int kCinRostral = 1, kCinCaudal = 10;
  constexpr int kLinRostral = 5, kLinCaudal = 5;
  using T = UnitType;
  return {
      {T::EIN, T::EIN, false, +0.4, kEinRostral, kEinCaudal},  {T::EIN, T::CIN, false, +3.0, kEinRostral, kEinCaudal},
      {T::EIN, T::LIN, false, +13.0, kEinRostral, kEinCaudal}, {T::EIN, T::MN, false, +1.0, kEinRostral, kEinCaudal},
      {T::CIN, T::EIN, true, -2.0, kCinRostral, kCinCaudal},   {T::CIN, T::CIN, true, -2.0, kCinRostral, kCinCaudal},
      {T::CIN, T::LIN, true, -1.0, kCinRostral, kCinCaudal},   {T::CIN, T::MN, true, -2.0, kCinRostral, kCinCaudal},
      {T::LIN, T::CIN, false, -1.0, kLinRostral, kLinCaudal},
  };
}

int Cpg::unit(UnitType type, Side side, int segment) const {
  const int b = block_[type_index(type)][side_index(side)];
  if (b < 0) throw std::out_of_range("Cpg::unit: this CPG has no " + std::string(name(type)) + " units");
  const Block& blk = network_.blocks()[b];
  if (segment < 0 || segment >= blk.count) {
    throw std::out_of_range("Cpg::unit: " + std::string(type == UnitType::EC ? "site " : "segment ") +
                            std::to_string(segment) + " out of range [0, " + std::to_string(blk.count) + ") for " +
                            blk.label);
  }
  return blk.first_unit + segment;
}

void Cpg::apply_drive(const Drive& drive, NetworkState& state) const {
  // Called every step: the messages are built only on failure (no allocation on the hot path).
  if (!std::isfinite(drive.global)) throw ParameterError("drive", "global", "must be finite");
  if (!std::isfinite(drive.extra)) throw ParameterError("drive", "extra", "must be finite");
  if (!std::isfinite(drive.asymmetry)) throw ParameterError("drive", "asymmetry", "must be finite");
  // More extra segments than the chain has is the whole chain (a one-segment CPG keeps the default 5).
  if (drive.extra_segments < 0)
    throw ParameterError("drive", "extra_segments", "= " + std::to_string(drive.extra_segments) + " must be >= 0");
  for (UnitType t : kSegmentTypes) {
    for (Side side : {Side::Left, Side::Right}) {
      const double lr = side == Side::Left ? drive.asymmetry : -drive.asymmetry;
      const Block& blk = network_.blocks()[block_[type_index(t)][side_index(side)]];
      for (int s = 0; s < blk.count; ++s) {
        const double extra = s < drive.extra_segments ? drive.extra : 0.0;
        state.drive[blk.first_unit + s] = drive.global + extra + lr;
      }
    }
  }
}

void Cpg::set_stretch(int site, Side side, double elongation_m, NetworkState& state) const {
  if (!std::isfinite(elongation_m)) throw std::invalid_argument("Cpg::set_stretch: elongation must be finite");
  // A compressed side is not stretched: the receptor sees max(0, e) (paper §3.3).
  const double e = elongation_m > 0.0 ? elongation_m : 0.0;
  state.external[unit(UnitType::EC, side, site)] = params_.edge_cell_gain_per_m * e;
}

void Cpg::kick_left(NetworkState& state, double xi) const {
  for (UnitType t : {UnitType::EIN, UnitType::CIN}) {
    for (int s = 0; s < segments(); ++s) {
      const int u = unit(t, Side::Left, s);
      state.xi_exc[u] = xi;
      state.output[u] = unit_output(network_.params(u), state.xi_exc[u], state.xi_inh[u], state.adaptation[u]);
    }
  }
}

void validate(const CpgParams& params) {
  auto require = [](bool ok, const std::string& field, const std::string& problem) {
    if (!ok) throw ParameterError("cpg", field, problem);
  };
  require(params.segments >= 1, "segments", "= " + std::to_string(params.segments) + " must be >= 1");
  for (std::size_t k = 0; k < params.connections.size(); ++k) {
    const auto& c = params.connections[k];
    const std::string p = "connections[" + std::to_string(k) + "].";
    require(is_segment_type(c.from), p + "from", "must be EIN, CIN, LIN or MN");
    require(is_segment_type(c.to), p + "to", "must be EIN, CIN, LIN or MN");
    require(std::isfinite(c.weight), p + "weight", "must be finite");
    require(c.rostral_extent >= 0, p + "rostral_extent", "must be >= 0 segments");
    require(c.caudal_extent >= 0, p + "caudal_extent", "must be >= 0 segments");
  }
  for (int t = 0; t < 4; ++t) {
    require(std::isfinite(params.drive_weight[t]), "drive_weight." + std::string(name(kSegmentTypes[t])),
            "must be finite");
  }
  for (std::size_t k = 0; k < params.edge_cell_segments.size(); ++k) {
    const int s = params.edge_cell_segments[k];
    require(s >= 0 && s < params.segments, "edge_cell_segments[" + std::to_string(k) + "]",
            "= " + std::to_string(s) + " must be in [0, " + std::to_string(params.segments - 1) + "]");
  }
  require(std::isfinite(params.edge_cell_gain_per_m) && params.edge_cell_gain_per_m >= 0.0, "edge_cell_gain_per_m",
          "must be >= 0 per m");
  for (std::size_t k = 0; k < params.edge_cell_connections.size(); ++k) {
    const auto& c = params.edge_cell_connections[k];
    const std::string p = "edge_cell_connections[" + std::to_string(k) + "].";
    require(is_segment_type(c.to), p + "to", "must be EIN, CIN, LIN or MN");
    require(std::isfinite(c.weight), p + "weight", "must be finite");
    require(c.rostral_extent >= 0, p + "rostral_extent", "must be >= 0 segments");
    require(c.caudal_extent >= 0, p + "caudal_extent", "must be >= 0 segments");
  }
}

Cpg build_cpg(const CpgParams& params) { return build_cpg(params, CpgExtension{}); }

Cpg build_cpg(const CpgParams& params, const CpgExtension& extend) {
  validate(params);

  Cpg cpg;
  cpg.params_ = params;
  for (auto& row : cpg.block_) row = {-1, -1};
  NetworkBuilder b;
  for (int t = 0; t < 4; ++t) {
    const UnitType type = kSegmentTypes[t];
    for (Side side : {Side::Left, Side::Right}) {
      cpg.block_[type_index(type)][side_index(side)] =
          b.add_block(std::string(name(type)) + "/" + std::string(name(side)), type, side, params.segments,
                      params.units[type], params.drive_weight[t]);
    }
  }
  for (const auto& c : params.connections) {
    for (Side side : {Side::Left, Side::Right}) {
      const Side target_side = c.contralateral ? opposite(side) : side;
      b.add_band({cpg.block_[type_index(c.from)][side_index(side)],
                  cpg.block_[type_index(c.to)][side_index(target_side)], c.weight, c.rostral_extent, c.caudal_extent});
    }
  }

  const int sites = static_cast<int>(params.edge_cell_segments.size());
  if (sites > 0) {
    for (Side side : {Side::Left, Side::Right}) {
      // Edge cells get no brainstem drive: their only excitation is the stretch.
      cpg.block_[type_index(UnitType::EC)][side_index(side)] =
          b.add_block("EC/" + std::string(name(side)), UnitType::EC, side, sites, params.units[UnitType::EC], 0.0);
    }
    // Each connection is a band whose sources sit at the sites' segments: normalised like the
    // segmental bands (paper §2), a target receives the mean over the sites whose range reaches
    // it, so overlapping sites do not add up and the weight keeps its segmental scale.
    for (const auto& c : params.edge_cell_connections) {
      for (Side side : {Side::Left, Side::Right}) {
        const Side target_side = c.contralateral ? opposite(side) : side;
        b.add_band({cpg.block_[type_index(UnitType::EC)][side_index(side)],
                    cpg.block_[type_index(c.to)][side_index(target_side)], c.weight, c.rostral_extent, c.caudal_extent},
                   params.edge_cell_segments);
      }
    }
  }
  if (extend) extend(b, cpg.block_);
  cpg.network_ = std::move(b).build();
  return cpg;
}

}  // namespace animat::neural
