#pragma once
// The salamander's locomotion network (the paper, section 4.2 and its Figure 4): the swimming CPG
// (a Cpg chain) plus the walking CPG, two segmental oscillators that are copies of the swimming
// segment's interneurons (EIN, CIN, LIN and the connections among them). The anterior oscillator
// projects to the forelimb flexor/extensor MNs and the anterior trunk MNs, the posterior one to
// the hindlimb MNs and the posterior trunk (and tail) MNs. The walking CPG reaches motoneurons
// only, never the swimming CPG's interneurons, and the brainstem excites the two CPGs through
// separate pathways (SalamanderDrive). Connections within an oscillator and brainstem →
// oscillator are copied from the swimming segment; the evolved ones are the WalkingConnections.
// All of it is left/right symmetric: a connection stands for its left and its right copy.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "animat/neural/cpg.hpp"
#include "animat/neural/network.hpp"

namespace animat::neural {

enum class WalkingSegment : std::uint8_t { Anterior, Posterior };
inline constexpr std::array<WalkingSegment, 2> kWalkingSegments{WalkingSegment::Anterior, WalkingSegment::Posterior};

// One end of a walking connection: an interneuron of an oscillator, a motoneuron group of the
// oscillator's region (its girdle's limb flexors or extensors, or the trunk MNs of its joints), or
// the brainstem (a source only).
enum class WalkingCell : std::uint8_t { EIN, CIN, LIN, Flexor, Extensor, Trunk, Brainstem };

struct WalkingEnd {
  WalkingSegment segment = WalkingSegment::Anterior;  // ignored for the brainstem
  WalkingCell cell = WalkingCell::EIN;
  bool operator==(const WalkingEnd&) const = default;
};

// Text form, as scene files write it: "anterior.EIN", "posterior.LIN", "fore.flexor",
// "hind.extensor", "anterior.trunk", "posterior.trunk", "brainstem".
std::string to_string(WalkingEnd end);
std::optional<WalkingEnd> walking_end_from_string(std::string_view text);
bool is_interneuron(WalkingCell cell);

// A left/right symmetric pair of synapses (or, from the brainstem, of drive weights).
// Allowed: interneuron → a motoneuron group of its own region, interneuron → interneuron of the
// other oscillator, brainstem → any motoneuron group (ipsilateral only: each side's brainstem
// pathway reaches its own side). A connection onto the trunk reaches every trunk MN of the region.
struct WalkingConnection {
  WalkingEnd from;
  WalkingEnd to;
  bool contralateral = false;
  double weight = 0.0;  // dimensionless; < 0 inhibitory
};

struct WalkingParams {
  // The oscillator's own connections (from, to in EIN/CIN/LIN; extents ignored: within one
  // oscillator), copied from the swimming segment; connections onto MN are the evolved ones.
  std::vector<SegmentConnection> segment;
  std::array<double, 3> drive_weight{2.0, 7.0, 5.0};  // brainstem → EIN, CIN, LIN, copied
  std::vector<WalkingConnection> connections;
  // The chain segments whose MNs drive the anterior and the posterior trunk joints.
  std::vector<int> anterior_mn_segments;
  std::vector<int> posterior_mn_segments;

  // Copies the segment of a swimming CPG: its interneuron connections and drive weights.
  static WalkingParams from_swimming(const CpgParams& swimming);
};

// Whether a presynaptic interneuron type is inhibitory in a segment: its connections within the
// segment are all ≤ 0 and one is < 0 (Ekeberg's: EIN excitatory, CIN and LIN inhibitory).
bool is_inhibitory(UnitType type, const std::vector<SegmentConnection>& segment);
// Whether a walking connection's source is an inhibitory interneuron (the brainstem is not).
bool is_inhibitory_source(WalkingEnd from, const std::vector<SegmentConnection>& segment);

// The brainstem levels of the two pathways, plus the hold of the limbs (swimming with the limbs
// along the trunk: the paper, section 4.2, "Results"), all dimensionless.
struct SalamanderDrive {
  Drive swimming;                  // the swimming CPG's plan (Cpg::apply_drive)
  double walking = 0.0;            // reaches the walking oscillators and, through the brainstem → MN
                                   // connections, the limb and trunk MNs
  double walking_asymmetry = 0.0;  // added to `walking` on the left side, subtracted on the right
  double limb_flexor = 0.0;        // ξ+ input to every limb flexor MN
  // The walking oscillators held silent (the walking CPG "not excited" while swimming). Zero
  // drive is not rest in Ekeberg's model: an EIN (Θ = −0.2) fires without input, and an
  // oscillator whose EINs excite themselves strongly latches into a tonic state that its
  // projections carry to the limb and trunk MNs (docs/reproduction.md §7b). Held, each walking
  // interneuron's ξ+ is pulled to its threshold minus every excitatory weight onto it (outputs are
  // ≤ 1), so no input can make it fire, and its drive is ignored. The brainstem → MN part of the
  // pathway still carries `walking`.
  bool walking_silent = false;
};

class SalamanderCpg {
 public:
  const Cpg& swimming() const { return cpg_; }
  const Network& network() const { return cpg_.network(); }
  const WalkingParams& walking_params() const { return walking_; }

  int walking_unit(WalkingSegment segment, UnitType type, Side side) const;  // type EIN, CIN or LIN
  // The flexor (flexor = true) or extensor MN of the limb on `side` of the segment's girdle
  // (anterior: forelimbs).
  int limb_mn(WalkingSegment segment, bool flexor, Side side) const;
  const std::vector<int>& trunk_mn_segments(WalkingSegment segment) const;

  // Both pathways (and the limb hold, and the walking oscillators' silencing) into state.drive
  // and state.external; callable whenever the plan changes. std::invalid_argument naming the
  // drive field if a level is not finite.
  void apply_drive(const SalamanderDrive& drive, NetworkState& state) const;
  // Excites the left interneurons of the anterior oscillator (the paper's asymmetric initial
  // state for walking): sets their ξ+ to `xi` and their outputs to match.
  void kick_walking_left(NetworkState& state, double xi = 1.0) const;

 private:
  friend SalamanderCpg build_salamander_cpg(const CpgParams&, const WalkingParams&);
  Cpg cpg_;
  WalkingParams walking_;
  // [segment][type 0..2][side] → unit; [segment][flexor ? 0 : 1][side] → unit
  std::array<std::array<std::array<int, 2>, 3>, 2> inter_{};
  std::array<std::array<std::array<int, 2>, 2>, 2> limb_{};
  // Brainstem → trunk MN weight per segment (summed over the connections): the walking pathway
  // enters those MNs as external input, since their drive weight serves the swimming pathway.
  std::array<double, 2> trunk_brainstem_{};
};

// The architecture's rules for the connections (see WalkingConnection) and the sign of each
// weight against its presynaptic cell in `segment`. ParameterError with owner "walking" and field
// "connections[k].from|to|side|weight" otherwise.
void check_walking_connections(const std::vector<WalkingConnection>& connections,
                               const std::vector<SegmentConnection>& segment);

// Throws std::invalid_argument naming the field on an invalid parameter, and ParameterError (as
// check_walking_connections) for a connection the architecture does not allow or a weight of the
// wrong sign for its presynaptic cell.
SalamanderCpg build_salamander_cpg(const CpgParams& swimming, const WalkingParams& walking);

// The walking genome (the paper, section 4.2, "Encoding"): one gene per allowed symmetric
// connection, in the fixed order of walking_gene_slots() (weights left 0): for each oscillator
// (anterior, posterior) each interneuron (EIN, CIN, LIN) onto flexor, extensor and trunk, ipsi- and
// contralateral (36); brainstem onto each region's flexor, extensor and trunk (6); each
// interneuron onto each interneuron of the other oscillator, ipsi- and contralateral (36): 78.
// The paper's gene count is not recovered (a two-digit number).
std::vector<WalkingConnection> walking_gene_slots();

// Linear gene → weight maps: a gene g in [0, 1] gives −inhibitory_max·(1 − g) (the range
// [−inhibitory_max, 0]) from an inhibitory presynaptic cell, excitatory_max·g otherwise. The paper: [−X, 0] and [0, XY]
// with X one digit and XY two (values not recovered); the defaults 5 and 10 are a documented choice.
struct WalkingGeneRanges {
  double inhibitory_max = 5.0;
  double excitatory_max = 10.0;
  friend bool operator==(const WalkingGeneRanges&, const WalkingGeneRanges&) = default;
};

// Genes → connections (zero weights dropped). genes.size() must equal walking_gene_slots().size()
// and each gene be in [0, 1] (std::invalid_argument otherwise).
std::vector<WalkingConnection> decode_walking_genome(std::span<const double> genes,
                                                     const std::vector<SegmentConnection>& segment,
                                                     const WalkingGeneRanges& ranges = {});

}  // namespace animat::neural
