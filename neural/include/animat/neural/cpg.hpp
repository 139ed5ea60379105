#pragma once
// Builders of Ekeberg's lamprey CPG (paper §2): one segment, the chain of segments with
// rostral/caudal extents, and edge cells whose stretch input the caller sets each step.
#include <array>
#include <functional>
#include <vector>

#include "animat/neural/network.hpp"

namespace animat::neural {

// The four cell types a segmental oscillator is made of (edge cells are added separately).
inline constexpr std::array<UnitType, 4> kSegmentTypes{UnitType::EIN, UnitType::CIN, UnitType::LIN, UnitType::MN};

// A segmental connection, extended to the same target type in neighbouring segments.
struct SegmentConnection {
  UnitType from = UnitType::EIN;
  UnitType to = UnitType::EIN;
  bool contralateral = false;
  double weight = 0.0;     // dimensionless, < 0 inhibitory
  int rostral_extent = 0;  // segments the projection reaches towards the head
  int caudal_extent = 0;   // segments it reaches towards the tail
};

// A connection from the edge cells of one site to cells of the segments around that site (the
// EC of the left side projects to the left side when ipsilateral, to the right when contra).
// Normalised like the segmental bands: a target receives weight × the mean output of the sites
// whose range reaches it (nothing if none does), so overlapping sites do not add up.
struct EdgeCellConnection {
  UnitType to = UnitType::MN;
  bool contralateral = false;
  double weight = 0.0;     // dimensionless, < 0 inhibitory
  int rostral_extent = 0;  // segments, around the site's segment
  int caudal_extent = 0;   // segments
};

struct CpgParams {
  int segments = 100;  // paper §2 [E]
  UnitTable units = UnitTable::ekeberg();
  // Ekeberg's segment (paper §2) with the extents of paper §2 [I]: EIN, LIN 5/5, CIN 1/10.
  std::vector<SegmentConnection> connections = ekeberg_connections();
  // Brainstem → EIN, CIN, LIN, MN (paper §2), dimensionless. Edge cells get no drive.
  std::array<double, 4> drive_weight{2.0, 7.0, 5.0, 5.0};

  // Edge cells: one left/right pair per site, at these segment indices (empty: none).
  std::vector<int> edge_cell_segments;
  double edge_cell_gain_per_m = 200.0;                    // EC ξ+ input per metre of elongation of its side [I]
  std::vector<EdgeCellConnection> edge_cell_connections;  // none by default: the GA sets them

  static std::vector<SegmentConnection> ekeberg_connections();
};

// Brainstem drive plan (fixed key names, see the simulate command): levels are dimensionless.
struct Drive {
  double global = 0.4;     // tonic drive to every segment, both sides
  double extra = 0.0;      // added on the first `extra_segments` rostral segments
  int extra_segments = 5;  // paper §2 [I]; more than the chain has means the whole chain
  double asymmetry = 0.0;  // added on the left side, subtracted on the right
};

// The block index of the chain's units per [type][side] (−1 if absent), for an extension.
using CpgBlocks = std::array<std::array<int, 2>, kUnitTypes>;
// Called by build_cpg after the chain (and its edge cells) are in the builder: adds further units
// and synapses to the same network (the salamander's walking CPG). The chain's units keep their
// indices and everything the chain does.
using CpgExtension = std::function<void(NetworkBuilder& builder, const CpgBlocks& chain)>;

class Cpg {
 public:
  const Network& network() const { return network_; }
  const CpgParams& params() const { return params_; }
  int segments() const { return params_.segments; }
  int edge_cell_sites() const { return static_cast<int>(params_.edge_cell_segments.size()); }
  // Flat unit index; segment = site index for EC. std::out_of_range if absent or out of range.
  int unit(UnitType type, Side side, int segment) const;
  int mn(int segment, Side side) const { return unit(UnitType::MN, side, segment); }

  // Sets state.drive of every segmental unit (edge cells get none); std::invalid_argument naming
  // the drive.* field if a level is not finite or extra_segments < 0.
  void apply_drive(const Drive& drive, NetworkState& state) const;
  // Elongation of one side at an edge-cell site, in m; sets that EC's external input to
  // edge_cell_gain_per_m × max(0, elongation) (a compressed side is not stretched).
  // std::out_of_range for a bad site, std::invalid_argument for a non-finite elongation.
  void set_stretch(int site, Side side, double elongation_m, NetworkState& state) const;
  // Excites the left EIN and CIN of every segment (numerics [I]): sets their ξ+ to `xi` and
  // their output to match. Breaks the left/right symmetry of the all-zero initial state.
  void kick_left(NetworkState& state, double xi = 1.0) const;

 private:
  friend Cpg build_cpg(const CpgParams& params, const CpgExtension& extend);
  Network network_;
  CpgParams params_;
  CpgBlocks block_{};  // [type][side] → block index, −1 if absent
};

// Throws ParameterError naming the field of CpgParams ("connections[3].weight", ...) and what
// is allowed.
void validate(const CpgParams& params);

// Validates `params` as validate() does, then builds the network.
Cpg build_cpg(const CpgParams& params);
// The same, with `extend` adding units and synapses after the chain (see CpgExtension).
Cpg build_cpg(const CpgParams& params, const CpgExtension& extend);

}  // namespace animat::neural
