#include "animat/neural/walking.hpp"

#include "animat/neural/parameter_error.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace animat::neural {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

constexpr std::array<UnitType, 3> kInterneurons{UnitType::EIN, UnitType::CIN, UnitType::LIN};

int seg_index(WalkingSegment s) { return s == WalkingSegment::Anterior ? 0 : 1; }
int side_index(Side s) { return s == Side::Left ? 0 : 1; }
WalkingSegment other(WalkingSegment s) {
  return s == WalkingSegment::Anterior ? WalkingSegment::Posterior : WalkingSegment::Anterior;
}

std::optional<int> interneuron_index(UnitType t) {
  for (int i = 0; i < 3; ++i)
    if (kInterneurons[static_cast<std::size_t>(i)] == t) return i;
  return std::nullopt;
}

UnitType interneuron_type(WalkingCell c) {
  return c == WalkingCell::EIN ? UnitType::EIN : c == WalkingCell::CIN ? UnitType::CIN : UnitType::LIN;
}

const char* region_name(WalkingSegment s, WalkingCell c) {
  // Limb MNs are named by girdle, everything else by oscillator.
  if (c == WalkingCell::Flexor || c == WalkingCell::Extensor) return s == WalkingSegment::Anterior ? "fore" : "hind";
  return s == WalkingSegment::Anterior ? "anterior" : "posterior";
}

const char* cell_name(WalkingCell c) {
  switch (c) {
    case WalkingCell::EIN:
      return "EIN";
    case WalkingCell::CIN:
      return "CIN";
    case WalkingCell::LIN:
      return "LIN";
    case WalkingCell::Flexor:
      return "flexor";
    case WalkingCell::Extensor:
      return "extensor";
    case WalkingCell::Trunk:
      return "trunk";
    case WalkingCell::Brainstem:
      return "brainstem";
  }
  return "?";
}

}  // namespace

bool is_interneuron(WalkingCell c) { return c == WalkingCell::EIN || c == WalkingCell::CIN || c == WalkingCell::LIN; }

std::string to_string(WalkingEnd end) {
  if (end.cell == WalkingCell::Brainstem) return "brainstem";
  return std::string(region_name(end.segment, end.cell)) + "." + cell_name(end.cell);
}

std::optional<WalkingEnd> walking_end_from_string(std::string_view text) {
  if (text == "brainstem") return WalkingEnd{WalkingSegment::Anterior, WalkingCell::Brainstem};
  for (WalkingSegment s : kWalkingSegments) {
    for (WalkingCell c : {WalkingCell::EIN, WalkingCell::CIN, WalkingCell::LIN, WalkingCell::Flexor,
                          WalkingCell::Extensor, WalkingCell::Trunk}) {
      if (to_string(WalkingEnd{s, c}) == text) return WalkingEnd{s, c};
    }
  }
  return std::nullopt;
}

bool is_inhibitory(UnitType type, const std::vector<SegmentConnection>& segment) {
  bool negative = false, positive = false;
  for (const auto& c : segment) {
    if (c.from != type) continue;
    negative = negative || c.weight < 0.0;
    positive = positive || c.weight > 0.0;
  }
  return negative && !positive;
}

WalkingParams WalkingParams::from_swimming(const CpgParams& swimming) {
  WalkingParams w;
  for (const auto& c : swimming.connections) {
    if (interneuron_index(c.from) && interneuron_index(c.to)) w.segment.push_back(c);
  }
  for (std::size_t i = 0; i < 3; ++i) w.drive_weight[i] = swimming.drive_weight[i];
  return w;
}

int SalamanderCpg::walking_unit(WalkingSegment segment, UnitType type, Side side) const {
  const auto i = interneuron_index(type);
  if (!i) throw std::out_of_range("SalamanderCpg::walking_unit: the walking oscillators hold EIN, CIN and LIN only");
  return inter_[static_cast<std::size_t>(seg_index(segment))][static_cast<std::size_t>(*i)]
               [static_cast<std::size_t>(side_index(side))];
}

int SalamanderCpg::limb_mn(WalkingSegment segment, bool flexor, Side side) const {
  return limb_[static_cast<std::size_t>(seg_index(segment))][flexor ? 0 : 1]
              [static_cast<std::size_t>(side_index(side))];
}

const std::vector<int>& SalamanderCpg::trunk_mn_segments(WalkingSegment segment) const {
  return segment == WalkingSegment::Anterior ? walking_.anterior_mn_segments : walking_.posterior_mn_segments;
}

void SalamanderCpg::apply_drive(const SalamanderDrive& drive, NetworkState& state) const {
  if (!std::isfinite(drive.walking)) throw std::invalid_argument("drive.walking must be finite");
  if (!std::isfinite(drive.walking_asymmetry)) throw std::invalid_argument("drive.walking_asymmetry must be finite");
  if (!std::isfinite(drive.limb_flexor)) throw std::invalid_argument("drive.limb_flexor must be finite");
  cpg_.apply_drive(drive.swimming, state);
  // The walking pathway's level on each side: the asymmetry as the swimming pathway's (Drive).
  const std::array<double, 2> level{drive.walking + drive.walking_asymmetry, drive.walking - drive.walking_asymmetry};
  // The hold of a silenced interneuron: Θ − Σ w⁺ over its excitatory synapses (every output ≤ 1).
  std::vector<double> excitation;
  if (drive.walking_silent) {
    excitation.assign(state.external.size(), 0.0);
    for (const auto& syn : network().expanded_synapses())
      if (syn.weight > 0.0) excitation[static_cast<std::size_t>(syn.target_unit)] += syn.weight;
  }
  for (std::size_t s = 0; s < 2; ++s) {
    for (const auto& type : inter_[s]) {
      for (std::size_t side = 0; side < 2; ++side) {
        const auto u = static_cast<std::size_t>(type[side]);
        state.drive[u] = drive.walking_silent ? 0.0 : level[side];
        state.external[u] =
            drive.walking_silent ? network().params(static_cast<int>(u)).threshold - excitation[u] : 0.0;
      }
    }
    // Limb MNs carry their brainstem weights as drive weights: the walking level is their drive.
    for (std::size_t k = 0; k < 2; ++k)
      for (std::size_t side = 0; side < 2; ++side)
        state.drive[static_cast<std::size_t>(limb_[s][k][side])] = level[side];
    for (int u : limb_[s][0]) state.external[static_cast<std::size_t>(u)] = drive.limb_flexor;
    const WalkingSegment seg = s == 0 ? WalkingSegment::Anterior : WalkingSegment::Posterior;
    for (int chain_segment : trunk_mn_segments(seg)) {
      for (Side side : {Side::Left, Side::Right}) {
        state.external[static_cast<std::size_t>(cpg_.mn(chain_segment, side))] =
            level[static_cast<std::size_t>(side_index(side))] * trunk_brainstem_[s];
      }
    }
  }
}

void SalamanderCpg::kick_walking_left(NetworkState& state, double xi) const {
  for (UnitType t : kInterneurons) {
    const auto u = static_cast<std::size_t>(walking_unit(WalkingSegment::Anterior, t, Side::Left));
    state.xi_exc[u] = xi;
    state.output[u] =
        unit_output(network().params(static_cast<int>(u)), state.xi_exc[u], state.xi_inh[u], state.adaptation[u]);
  }
}

void check_walking_connections(const std::vector<WalkingConnection>& connections,
                               const std::vector<SegmentConnection>& segment) {
  for (std::size_t k = 0; k < connections.size(); ++k) {
    const auto& c = connections[k];
    const std::string p = "connections[" + std::to_string(k) + "].";
    auto check = [&](bool ok, const char* field, const std::string& problem) {
      if (!ok) throw ParameterError("walking", p + field, problem);
    };
    check(std::isfinite(c.weight), "weight", "must be finite");
    check(c.from.cell == WalkingCell::Brainstem || is_interneuron(c.from.cell), "from",
          "must be an interneuron of an oscillator or the brainstem, got " + to_string(c.from));
    check(c.to.cell != WalkingCell::Brainstem, "to", "cannot be the brainstem");
    if (c.from.cell == WalkingCell::Brainstem) {
      check(!is_interneuron(c.to.cell), "to",
            "= " + to_string(c.to) +
                ": brainstem → oscillator connections are fixed (copied from the swimming "
                "segment); from the brainstem, to must be a flexor, extensor or trunk");
      check(!c.contralateral, "side",
            "must be ipsilateral from the brainstem (each side's pathway reaches its own side)");
      check(c.weight >= 0.0, "weight",
            "= " + std::to_string(c.weight) + " must be >= 0 from the brainstem (excitatory)");
      continue;
    }
    if (is_interneuron(c.to.cell)) {
      check(c.to.segment != c.from.segment, "to",
            "= " + to_string(c.to) +
                ": connections within an oscillator are fixed (copied from the swimming segment); " +
                to_string(c.from) + " may reach the other oscillator's interneurons only");
    } else {
      check(c.to.segment == c.from.segment, "to",
            "= " + to_string(c.to) + ": the " +
                std::string(c.from.segment == WalkingSegment::Anterior ? "anterior" : "posterior") +
                " oscillator projects to its own region's MNs only");
    }
    const UnitType from_type = interneuron_type(c.from.cell);
    if (is_inhibitory(from_type, segment)) {
      check(c.weight <= 0.0, "weight",
            "= " + std::to_string(c.weight) + " must be <= 0: " + std::string(name(from_type)) +
                " is inhibitory in the segment");
    } else {
      check(c.weight >= 0.0, "weight",
            "= " + std::to_string(c.weight) + " must be >= 0: " + std::string(name(from_type)) +
                " is excitatory in the segment");
    }
  }
}

SalamanderCpg build_salamander_cpg(const CpgParams& swimming, const WalkingParams& walking) {
  for (std::size_t k = 0; k < walking.segment.size(); ++k) {
    const auto& c = walking.segment[k];
    require(interneuron_index(c.from) && interneuron_index(c.to),
            "walking.segment[" + std::to_string(k) + "]: from/to must be EIN, CIN or LIN");
    require(std::isfinite(c.weight), "walking.segment[" + std::to_string(k) + "]: weight must be finite");
  }
  for (std::size_t i = 0; i < 3; ++i)
    require(std::isfinite(walking.drive_weight[i]), "walking.drive_weight must be finite");
  for (const auto* list : {&walking.anterior_mn_segments, &walking.posterior_mn_segments}) {
    for (int s : *list)
      require(s >= 0 && s < swimming.segments, "walking: trunk MN segment " + std::to_string(s) +
                                                   " is not in the chain [0, " + std::to_string(swimming.segments) +
                                                   ")");
  }
  check_walking_connections(walking.connections, walking.segment);
  std::array<double, 2> trunk_brainstem{};
  std::array<std::array<double, 2>, 2> limb_brainstem{};  // [segment][flexor ? 0 : 1]
  for (const auto& c : walking.connections) {
    if (c.from.cell != WalkingCell::Brainstem) continue;
    const auto s = static_cast<std::size_t>(seg_index(c.to.segment));
    if (c.to.cell == WalkingCell::Trunk)
      trunk_brainstem[s] += c.weight;
    else
      limb_brainstem[s][c.to.cell == WalkingCell::Flexor ? 0 : 1] += c.weight;
  }

  SalamanderCpg out;
  out.walking_ = walking;
  out.trunk_brainstem_ = trunk_brainstem;
  auto extend = [&](NetworkBuilder& b, const CpgBlocks& chain) {
    // Two positions per block: 0 = anterior oscillator, 1 = posterior.
    std::array<std::array<int, 2>, 3> inter_block{};
    for (std::size_t i = 0; i < 3; ++i) {
      const UnitType t = kInterneurons[i];
      for (Side side : {Side::Left, Side::Right}) {
        inter_block[i][static_cast<std::size_t>(side_index(side))] =
            b.add_block("walking." + std::string(name(t)) + "/" + std::string(name(side)), t, side, 2,
                        swimming.units[t], walking.drive_weight[i]);
      }
    }
    for (std::size_t s = 0; s < 2; ++s) {
      for (int k = 0; k < 2; ++k) {
        for (Side side : {Side::Left, Side::Right}) {
          const std::string label =
              std::string(s == 0 ? "fore" : "hind") + (k == 0 ? ".flexor/" : ".extensor/") + std::string(name(side));
          const int blk = b.add_block(label, UnitType::MN, side, 1, swimming.units[UnitType::MN],
                                      limb_brainstem[s][static_cast<std::size_t>(k)]);
          out.limb_[s][static_cast<std::size_t>(k)][static_cast<std::size_t>(side_index(side))] = b.unit(blk, 0);
        }
      }
    }
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t s = 0; s < 2; ++s)
        for (std::size_t side = 0; side < 2; ++side)
          out.inter_[s][i][side] = b.unit(inter_block[i][side], static_cast<int>(s));
    // Within each oscillator: the swimming segment's interneuron connections (extent 0).
    for (const auto& c : walking.segment) {
      for (Side side : {Side::Left, Side::Right}) {
        const Side target = c.contralateral ? opposite(side) : side;
        b.add_band({inter_block[static_cast<std::size_t>(*interneuron_index(c.from))]
                               [static_cast<std::size_t>(side_index(side))],
                    inter_block[static_cast<std::size_t>(*interneuron_index(c.to))]
                               [static_cast<std::size_t>(side_index(target))],
                    c.weight, 0, 0});
      }
    }
    const int mn_left = chain[static_cast<std::size_t>(UnitType::MN)][0];
    const int mn_right = chain[static_cast<std::size_t>(UnitType::MN)][1];
    for (const auto& c : walking.connections) {
      if (c.from.cell == WalkingCell::Brainstem || c.weight == 0.0) continue;
      for (Side side : {Side::Left, Side::Right}) {
        const Side target = c.contralateral ? opposite(side) : side;
        const int src = out.walking_unit(c.from.segment, interneuron_type(c.from.cell), side);
        if (is_interneuron(c.to.cell)) {
          b.add_synapse({src, out.walking_unit(c.to.segment, interneuron_type(c.to.cell), target), c.weight});
        } else if (c.to.cell == WalkingCell::Trunk) {
          for (int seg : out.trunk_mn_segments(c.to.segment))
            b.add_synapse({src, b.unit(target == Side::Left ? mn_left : mn_right, seg), c.weight});
        } else {
          b.add_synapse({src, out.limb_mn(c.to.segment, c.to.cell == WalkingCell::Flexor, target), c.weight});
        }
      }
    }
  };
  out.cpg_ = build_cpg(swimming, extend);
  return out;
}

bool is_inhibitory_source(WalkingEnd from, const std::vector<SegmentConnection>& segment) {
  return is_interneuron(from.cell) && is_inhibitory(interneuron_type(from.cell), segment);
}

std::vector<WalkingConnection> walking_gene_slots() {
  std::vector<WalkingConnection> slots;
  constexpr std::array<WalkingCell, 3> inter{WalkingCell::EIN, WalkingCell::CIN, WalkingCell::LIN};
  constexpr std::array<WalkingCell, 3> motor{WalkingCell::Flexor, WalkingCell::Extensor, WalkingCell::Trunk};
  for (WalkingSegment s : kWalkingSegments)
    for (WalkingCell from : inter)
      for (WalkingCell to : motor)
        for (bool contra : {false, true}) slots.push_back({{s, from}, {s, to}, contra, 0.0});
  for (WalkingSegment s : kWalkingSegments)
    for (WalkingCell to : motor)
      slots.push_back({{WalkingSegment::Anterior, WalkingCell::Brainstem}, {s, to}, false, 0.0});
  for (WalkingSegment s : kWalkingSegments)
    for (WalkingCell from : inter)
      for (WalkingCell to : inter)
        for (bool contra : {false, true}) slots.push_back({{s, from}, {other(s), to}, contra, 0.0});
  return slots;
}

std::vector<WalkingConnection> decode_walking_genome(std::span<const double> genes,
                                                     const std::vector<SegmentConnection>& segment,
                                                     const WalkingGeneRanges& ranges) {
  auto slots = walking_gene_slots();
  require(genes.size() == slots.size(),
          "walking genome: " + std::to_string(genes.size()) + " genes, the layout has " + std::to_string(slots.size()));
  require(std::isfinite(ranges.inhibitory_max) && ranges.inhibitory_max >= 0.0 &&
              std::isfinite(ranges.excitatory_max) && ranges.excitatory_max >= 0.0,
          "walking genome: weight ranges must be finite and >= 0");
  std::vector<WalkingConnection> out;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const double g = genes[i];
    require(g >= 0.0 && g <= 1.0,
            "walking genome: gene " + std::to_string(i) + " = " + std::to_string(g) + " must be in [0, 1]");
    WalkingConnection c = slots[i];
    const bool inhibitory = is_inhibitory_source(c.from, segment);
    // min + g · (max − min) on [−X, 0] or [0, XY], as every stage's genes (scenes::GeneSpec).
    c.weight = inhibitory ? -ranges.inhibitory_max * (1.0 - g) : ranges.excitatory_max * g;
    if (c.weight != 0.0) out.push_back(c);
  }
  return out;
}

}  // namespace animat::neural
