// The paper's claims (sections 2-4, Table 1 and the Discussion), one row each: what the paper
// says, how it is measured here with the criterion a run must meet, and how many runs must meet
// it (Need). Adding a claim is adding one row to claims() below.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "animat/scenes/problem.hpp"
#include "animat/scenes/report.hpp"
#include "animat/scenes/text.hpp"

namespace animat::scenes::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Metrics = std::vector<std::pair<std::string, double>>;

std::string not_run_text(const NodeResults& n) {
  if (!n.node) return "node " + n.name + " not in the campaign";
  return "no finished run of node " + n.name;
}

// "" when every run of the node finished, else how many did.
std::string partial_note(const NodeResults& n) {
  if (n.finished() == n.runs.size()) return "";
  return "node " + n.name + " partly run: " + std::to_string(n.finished()) + " of " + std::to_string(n.runs.size()) +
         " runs finished";
}

std::string joined(std::string a, const std::string& b) {
  if (a.empty()) return b;
  return b.empty() ? a : a + "; " + b;
}

// One value per finished run of a node from its best.json; a run without the value counts as not
// meeting the criterion.
ClaimValues over_runs(const CampaignResults& c, const std::string& node,
                      const std::function<std::optional<double>(const GenomeFile&)>& value,
                      const std::function<bool(double)>& criterion, std::string unit, int decimals) {
  ClaimValues v;
  v.unit = std::move(unit);
  v.decimals = decimals;
  const NodeResults& n = c.node(node);
  if (n.finished() == 0) {
    v.not_run = not_run_text(n);
    return v;
  }
  for (const auto& r : n.runs) {
    if (!r.best) continue;
    const std::optional<double> x = value(*r.best);
    v.values.push_back(x ? *x : kNaN);
    v.met.push_back(x && std::isfinite(*x) && criterion(*x));
  }
  v.note = partial_note(n);
  return v;
}

std::function<std::optional<double>(const GenomeFile&)> metric_of(std::string name) {
  return [name](const GenomeFile& g) { return metric(g.metrics, name); };
}

// A metric of best.json; for a best.json written before its stage measured that metric, the
// genome re-evaluated on its own spec, taken only when the re-evaluation gives the recorded
// fitness to the bit (so it is the evaluation that made the run). `remeasured` counts those runs;
// it must outlive the returned function's calls.
std::function<std::optional<double>(const GenomeFile&)> metric_or_reevaluated(std::string name, int& remeasured) {
  return [name, &remeasured](const GenomeFile& g) -> std::optional<double> {
    if (const auto x = metric(g.metrics, name)) return x;
    try {
      const ga::EvaluationResult r = make_stage_problem(g.spec)->evaluate(g.genome);
      if (r.fitness != g.fitness) return std::nullopt;
      const auto x = metric(r.metrics, name);
      if (x) ++remeasured;
      return x;
    } catch (const std::exception&) {
      return std::nullopt;  // a spec this build cannot evaluate: the run has no value
    }
  };
}

// The highest and lowest frequency of a stage (a) winner over the drives it oscillates at (the
// f_hz@<drive> metrics; 0 = no oscillation there).
std::optional<std::pair<double, double>> frequency_span(const Metrics& m) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& [k, f] : m)
    if (k.rfind("f_hz@", 0) == 0 && f > 0.0) {
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
  if (hi <= 0.0) return std::nullopt;
  return std::make_pair(lo, hi);
}

// A gene's value in its unit (GeneSpec::value), by gene name.
std::optional<double> gene_value(const GenomeFile& g, const std::string& name) {
  for (std::size_t i = 0; i < g.genes.size() && i < g.genome.size(); ++i)
    if (g.genes[i].name == name) return g.genes[i].value(g.genome[i]);
  return std::nullopt;
}

// The metric of grid point k of stage (b), "g<k>.<what>" (built in steps: GCC 12 warns of a false
// overlap, -Wrestrict, on "g" + ...).
std::string grid_key(int k, const std::string& what) {
  std::string key = "g";
  key += std::to_string(k);
  key += '.';
  key += what;
  return key;
}

// Across the stage (b) grid points g0..g2 of a winner: the spread (max − min) of a quantity.
std::optional<double> grid_spread(const Metrics& m, const std::string& what) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < 3; ++k) {
    const auto x = metric(m, grid_key(k, what));
    if (!x) return std::nullopt;
    lo = std::min(lo, *x);
    hi = std::max(hi, *x);
  }
  return hi - lo;
}

std::optional<double> min_grid_lag(const Metrics& m) {
  double lo = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const auto x = metric(m, grid_key(k, "lag"));
    if (!x) return std::nullopt;
    lo = std::min(lo, *x);
  }
  return 100.0 * lo;  // %/segment
}

// Relative frequency change from grid point g0 (0.4 + 0.3) to g2 (0.4 + 0.6), the extra drive.
std::optional<double> frequency_shift(const Metrics& m) {
  const auto f0 = metric(m, "g0.f_hz"), f2 = metric(m, "g2.f_hz");
  if (!f0 || !f2 || *f0 <= 0.0) return std::nullopt;
  return 100.0 * std::abs(*f2 - *f0) / *f0;
}

std::string ekeberg_note(const std::optional<Metrics>& e, const std::string& what, double value, int decimals,
                         const std::string& unit) {
  if (!e) return "Ekeberg's controller could not be measured";
  return "Ekeberg's: " + text::fixed(value, decimals) + (unit.empty() ? "" : " " + unit) + " (" + what + ")";
}

// Against a figure of Ekeberg's controller measured the same way; not run without it.
ClaimValues against_ekeberg(const CampaignResults& c, const std::string& node, const std::optional<Metrics>& ekeberg,
                            const std::function<std::optional<double>(const Metrics&)>& value, bool larger,
                            const std::string& what, std::string unit, int decimals) {
  const std::optional<double> e = ekeberg ? value(*ekeberg) : std::nullopt;
  ClaimValues v = over_runs(
      c, node, [&](const GenomeFile& g) { return value(g.metrics); },
      [&](double x) { return e && (larger ? x > *e : x < *e); }, unit, decimals);
  v.note = joined(ekeberg_note(ekeberg, what, e.value_or(kNaN), decimals, unit), v.note);
  return v;
}

// One value per walking row (Table 1, re-measured).
ClaimValues over_walkers(const CampaignResults& c, const std::function<std::optional<double>(const Table1Row&)>& value,
                         const std::function<bool(const Table1Row&, double)>& criterion, std::string unit,
                         int decimals) {
  ClaimValues v;
  v.unit = std::move(unit);
  v.decimals = decimals;
  if (c.walking.empty()) {
    v.not_run = "walking: " + c.walking_missing;
    return v;
  }
  for (const auto& r : c.walking) {
    const auto x = value(r);
    v.values.push_back(x ? *x : kNaN);
    v.met.push_back(x && std::isfinite(*x) && criterion(r, *x));
  }
  v.note = partial_note(c.node("walking"));
  return v;
}

bool antiphase(const std::optional<double>& phase) {
  return phase && classify_phase(*phase, GaitParams{}.phase_tolerance) == "antiphase";
}
bool left_right_antiphase(const Table1Row& r) {
  return antiphase(r.evaluation.gait.fore_left_right_phase) && antiphase(r.evaluation.gait.hind_left_right_phase);
}
std::optional<double> lr_distance(const Table1Row& r) {
  const auto& g = r.evaluation.gait;
  if (!g.fore_left_right_phase || !g.hind_left_right_phase) return std::nullopt;
  return std::max(std::abs(*g.fore_left_right_phase - 0.5), std::abs(*g.hind_left_right_phase - 0.5));
}
bool limb_used(const Table1Row& r, int limb) { return r.evaluation.gait.limbs[static_cast<std::size_t>(limb)].used; }

const std::string kTwoDigitHz = "upper end of two digits (10-99.9 Hz)";

std::vector<Claim> make_claims() {
  std::vector<Claim> t;
  // --- Section 2: Ekeberg's model as re-implemented ---
  t.push_back({"e.segment", "§2", "Ekeberg's segment oscillates from 1.6 Hz at its lowest drive",
               "Ekeberg's segment through the stage (a) evaluation: the lowest frequency over the drives it oscillates "
               "at; met within 0.1 Hz of 1.6 Hz",
               Need::one, [](const CampaignResults&, const Measurements& m) {
                 ClaimValues v;
                 v.unit = "Hz";
                 if (!m.ekeberg_segment) {
                   v.not_run = "Ekeberg's segment could not be measured";
                   return v;
                 }
                 const auto s = frequency_span(*m.ekeberg_segment);
                 v.values.push_back(s ? s->first : kNaN);
                 v.met.push_back(s && std::abs(s->first - 1.6) <= 0.1);
                 if (s) v.note = "range " + text::fixed(s->first, 2) + "–" + text::fixed(s->second, 2) + " Hz";
                 return v;
               }});
  // --- Section 3.1: stage (a), segmental oscillators ---
  t.push_back({"a.regular", "§3.1", "All runs give regular, frequency-tunable oscillators",
               "range_hz of best.json (the widest range over which the frequency rises with drive); met when the "
               "winner oscillates at ≥ 2 drives and its range is > 0",
               Need::all, [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "oscillator", metric_of("range_hz"), [](double x) { return x > 0.0; }, "Hz", 2);
               }});
  t.push_back({"a.wider", "§3.1", "Every winner covers a wider frequency range than Ekeberg's segment",
               "range_hz of best.json; met when above Ekeberg's segment's, scored by the same stage (a) evaluation",
               Need::all, [](const CampaignResults& c, const Measurements& m) {
                 return against_ekeberg(
                     c, "oscillator", m.ekeberg_segment, [](const Metrics& x) { return metric(x, "range_hz"); }, true,
                     "range_hz", "Hz", 2);
               }});
  t.push_back({"a.widest", "§3.1", "The widest range is #.#–##.# Hz (digits lost; a two-digit upper end)",
               "the highest frequency of the winner over the stage's drives (f_hz@ metrics); met at an " + kTwoDigitHz,
               Need::one, [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "oscillator",
                     [](const GenomeFile& g) -> std::optional<double> {
                       const auto s = frequency_span(g.metrics);
                       if (!s) return std::nullopt;
                       return s->second;
                     },
                     [](double x) { return x >= 10.0 && x < 100.0; }, "Hz", 2);
               }});
  t.push_back({"a.interneurons", "§3.1", "Most winners use only 4 interneurons",
               "interneurons of best.json (EIN, CIN, LIN with a connection, both sides counted); met at ≤ 4",
               Need::most, [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "oscillator", metric_of("interneurons"), [](double x) { return x <= 4.0; }, "", 0);
               }});
  t.push_back({"a.interneurons_active", "§3.1", "Most winners use only 4 interneurons (counted as the active ones)",
               "active_interneurons of best.json (types whose output rises above 0.01 at an oscillating drive level, "
               "both sides counted); met at ≤ 4",
               Need::most, [](const CampaignResults& c, const Measurements&) {
                 int remeasured = 0;
                 ClaimValues v = over_runs(
                     c, "oscillator", metric_or_reevaluated("active_interneurons", remeasured),
                     [](double x) { return x <= 4.0; }, "", 0);
                 if (remeasured > 0)
                   v.note = joined(v.note, std::to_string(remeasured) +
                                               " runs re-evaluated from their genomes (best.json without the metric; "
                                               "fitness matched to the bit)");
                 return v;
               }});
  // --- Section 3.1: the biologically constrained oscillator ---
  t.push_back(
      {"abio.wider", "§3.1",
       "With Ekeberg's connections and signs, evolved weights cover a frequency range much wider than Ekeberg's "
       "segment, closer to the real lamprey's",
       "range_hz of the oscillator_bio winners; met when above Ekeberg's segment's", Need::most,
       [](const CampaignResults& c, const Measurements& m) {
         return against_ekeberg(
             c, "oscillator_bio", m.ekeberg_segment, [](const Metrics& x) { return metric(x, "range_hz"); }, true,
             "range_hz", "Hz", 2);
       }});
  t.push_back({"abio.top", "§3.1",
               "The best biologically constrained solution reaches #.#–##.# Hz (two-digit upper end)",
               "the highest frequency of the oscillator_bio winner; met at an " + kTwoDigitHz, Need::one,
               [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "oscillator_bio",
                     [](const GenomeFile& g) -> std::optional<double> {
                       const auto s = frequency_span(g.metrics);
                       if (!s) return std::nullopt;
                       return s->second;
                     },
                     [](double x) { return x >= 10.0 && x < 100.0; }, "Hz", 2);
               }});
  t.push_back({"abio.how", "§3.1",
               "The range widens by stronger contralateral CIN → LIN and ipsilateral LIN → CIN inhibition",
               "the smaller of the two evolved weights (genes w.CIN>LIN.contra, w.LIN>CIN.ipsi); met when both exceed "
               "Ekeberg's 1",
               Need::most, [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "oscillator_bio",
                     [](const GenomeFile& g) -> std::optional<double> {
                       const auto a = gene_value(g, "w.CIN>LIN.contra"), b = gene_value(g, "w.LIN>CIN.ipsi");
                       if (!a || !b) return std::nullopt;
                       return std::min(std::abs(*a), std::abs(*b));
                     },
                     [](double x) { return x > 1.0; }, "", 2);
               }});
  // --- Section 3.2: stage (b), coupling ---
  auto waves = [](const std::string& node) {
    return [node](const CampaignResults& c, const Measurements&) {
      return over_runs(
          c, node, [](const GenomeFile& g) { return min_grid_lag(g.metrics); }, [](double x) { return x > 0.0; },
          "%/segment", 2);
    };
  };
  t.push_back({"b.waves", "§3.2", "Stable travelling waves in all runs",
               "the smallest head-to-tail lag of the winner over the three drive points of stage (b) (g0-g2.lag); met "
               "when > 0 at all three",
               Need::all, waves("coupling")});
  t.push_back({"b.wavelength", "§3.2", "The wave length is tunable: more rostral (extra) drive, shorter wave",
               "lag at 0.4 + 0.6 minus lag at 0.4 + 0.3 (global + extra; g2.lag − g0.lag); met when > 0", Need::all,
               [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "coupling",
                     [](const GenomeFile& g) -> std::optional<double> {
                       const auto a = metric(g.metrics, "g2.lag"), b = metric(g.metrics, "g0.lag");
                       if (!a || !b) return std::nullopt;
                       return 100.0 * (*a - *b);
                     },
                     [](double x) { return x > 0.0; }, "%/segment", 3);
               }});
  t.push_back({"b.speed_extra", "§3.2, Discussion", "Speed is tunable through the extra drive (the wave length)",
               "speed at 0.4 + 0.6 over speed at 0.4 + 0.3 (g2 / g0.speed_m_s); met when > 1", Need::all,
               [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "coupling",
                     [](const GenomeFile& g) -> std::optional<double> {
                       const auto a = metric(g.metrics, "g2.speed_m_s"), b = metric(g.metrics, "g0.speed_m_s");
                       if (!a || !b || *b <= 0.0) return std::nullopt;
                       return *a / *b;
                     },
                     [](double x) { return x > 1.0; }, "×", 2);
               }});
  t.push_back({"b.speed_global", "§3.2, Discussion", "Speed is tunable through the global drive (the frequency)",
               "re-simulated at drive.global 0.3 and 0.7 (the scene's extra drive): speed at 0.7 minus at 0.3; met "
               "when > 0",
               Need::all, [](const CampaignResults& c, const Measurements& m) {
                 ClaimValues v;
                 v.unit = "m/s";
                 v.decimals = 3;
                 const NodeResults& n = c.node("coupling");
                 if (n.finished() == 0) {
                   v.not_run = not_run_text(n);
                   return v;
                 }
                 const auto& lv = speed_drive_levels();
                 const auto at = [&](const SpeedCurve& s, double d) -> std::optional<double> {
                   for (std::size_t k = 0; k < lv.size(); ++k)
                     if (std::abs(lv[k] - d) < 1e-9) return s.speed_m_s[k];
                   return std::nullopt;
                 };
                 for (const auto& s : m.speed_vs_drive) {
                   if (s.label.rfind("coupling seed", 0) != 0) continue;
                   const auto lo = at(s, 0.3), hi = at(s, 0.7);
                   v.values.push_back(lo && hi ? *hi - *lo : kNaN);
                   v.met.push_back(lo && hi && *hi > *lo);
                 }
                 if (!m.speed_vs_drive.empty()) {
                   const auto lo = at(m.speed_vs_drive.front(), 0.3), hi = at(m.speed_vs_drive.front(), 0.7);
                   if (lo && hi) v.note = ekeberg_note(m.ekeberg_chain, "the same runs", *hi - *lo, 3, "m/s");
                 }
                 v.note = joined(v.note, partial_note(n));
                 return v;
               }});
  t.push_back({"b.turning", "§3.2, Discussion", "Turning emerges when the drive is asymmetric",
               "re-simulated at drive.asymmetry +0.05 and −0.05: half the difference of the two heading changes, each "
               "against the symmetric run; met when they turn opposite ways by more than 0.1 rad each",
               Need::all, [](const CampaignResults& c, const Measurements& m) {
                 ClaimValues v;
                 v.unit = "rad";
                 const NodeResults& n = c.node("coupling");
                 if (n.finished() == 0) {
                   v.not_run = not_run_text(n);
                   return v;
                 }
                 for (std::size_t i = 0; i < n.runs.size() && i < m.turning.size(); ++i) {
                   if (!n.runs[i].best) continue;
                   const auto& turn = m.turning[i];
                   v.values.push_back(turn ? 0.5 * std::abs(turn->first - turn->second) : kNaN);
                   v.met.push_back(turn && std::abs(turn->first) > 0.1 && std::abs(turn->second) > 0.1 &&
                                   (turn->first > 0.0) != (turn->second > 0.0));
                 }
                 v.note = partial_note(n);
                 return v;
               }});
  const auto range_claim = [&t](const std::string& id, const std::string& what, const std::string& quantity,
                                std::string unit, int decimals, double scale) {
    t.push_back({id, "§3.2", "Wider " + what + " range than Ekeberg's model",
                 "max − min of " + quantity +
                     " over the three drive points of stage (b); met when above Ekeberg's "
                     "chain's, measured by the same evaluation",
                 Need::most, [quantity, unit, decimals, scale, what](const CampaignResults& c, const Measurements& m) {
                   return against_ekeberg(
                       c, "coupling", m.ekeberg_chain,
                       [quantity, scale](const Metrics& x) -> std::optional<double> {
                         const auto s = grid_spread(x, quantity);
                         if (!s) return std::nullopt;
                         return scale * *s;
                       },
                       true, what + " range", unit, decimals);
                 }});
  };
  range_claim("b.range_f", "frequency", "f_hz", "Hz", 2, 1.0);
  range_claim("b.range_lag", "phase lag", "lag", "%/segment", 2, 100.0);
  range_claim("b.range_speed", "speed", "speed_m_s", "m/s", 3, 1.0);
  t.push_back(
      {"b.independence", "§3.2", "Frequency and phase are less independent than in Ekeberg's model",
       "the frequency change from 0.4 + 0.3 to 0.4 + 0.6 (extra drive, which sets the lag), % of the first; met "
       "when above Ekeberg's chain's",
       Need::most, [](const CampaignResults& c, const Measurements& m) {
         return against_ekeberg(c, "coupling", m.ekeberg_chain, frequency_shift, true, "frequency change", "%", 1);
       }});
  t.push_back({"b.top_speed", "§3.2", "The fastest evolved swimmer reaches 0.6# m/s",
               "v_max_m_s of best.json (the fastest of the three drive points); met at ≥ 0.60 m/s", Need::one,
               [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "coupling", metric_of("v_max_m_s"), [](double x) { return x >= 0.6; }, "m/s", 3);
               }});
  // --- Section 3.2: the biologically constrained coupling ---
  t.push_back({"bbio.waves", "§3.2", "On Ekeberg's segment and pattern, the five runs give stable travelling waves",
               "as b.waves, for the coupling_bio winners", Need::all, waves("coupling_bio")});
  t.push_back({"bbio.top_speed", "§3.2", "Slightly higher top speeds than Ekeberg's coupling",
               "v_max_m_s of the coupling_bio winners; met when above Ekeberg's chain's", Need::most,
               [](const CampaignResults& c, const Measurements& m) {
                 return against_ekeberg(
                     c, "coupling_bio", m.ekeberg_chain, [](const Metrics& x) { return metric(x, "v_max_m_s"); }, true,
                     "v_max_m_s", "m/s", 3);
               }});
  t.push_back({"bbio.mixed", "§3.2", "No dominant direction: mixed rostral and caudal asymmetries per connection",
               "interneuron types whose rostral extent exceeds the caudal one (genes rostral.X, caudal.X); met when at "
               "least one type leans each way",
               Need::most, [](const CampaignResults& c, const Measurements&) {
                 ClaimValues v = over_runs(
                     c, "coupling_bio",
                     [](const GenomeFile& g) -> std::optional<double> {
                       int rostral = 0, caudal = 0;
                       for (const auto& gs : g.genes) {
                         if (gs.name.rfind("rostral.", 0) != 0) continue;
                         const auto r = gene_value(g, gs.name), k = gene_value(g, "caudal." + gs.name.substr(8));
                         if (!r || !k) return std::nullopt;
                         rostral += std::lround(*r) > std::lround(*k) ? 1 : 0;
                         caudal += std::lround(*r) < std::lround(*k) ? 1 : 0;
                       }
                       if (rostral + caudal == 0) return 0.0;
                       return rostral > 0 && caudal > 0 ? static_cast<double>(rostral) : -1.0;
                     },
                     [](double x) { return x > 0.0; }, "types", 0);
                 v.note = joined("−1: every asymmetric type leans the same way", v.note);
                 return v;
               }});
  // --- Section 3.3: stage (c), feedback at the speed barrier ---
  t.push_back({"c.cross", "§3.3", "All runs cross the speed barrier", "crossed of best.json; met when 1", Need::all,
               [](const CampaignResults& c, const Measurements&) {
                 return over_runs(
                     c, "feedback", metric_of("crossed"), [](double x) { return x > 0.5; }, "", 0);
               }});
  t.push_back({"c.no_feedback", "§3.3",
               "Without feedback the controller does not cross: it turns until perpendicular to its heading",
               "the input controller with every edge-cell weight 0 through the stage (c) evaluation: heading change; "
               "met when it did not cross and turned by ≥ 1 rad",
               Need::one, [](const CampaignResults& c, const Measurements& m) {
                 ClaimValues v;
                 v.unit = "rad";
                 if (!m.no_feedback) {
                   v.not_run = c.node("feedback").finished() == 0 ? not_run_text(c.node("feedback"))
                                                                  : "the barrier run without feedback failed";
                   return v;
                 }
                 const auto crossed = metric(*m.no_feedback, "crossed"),
                            h = metric(*m.no_feedback, "heading_change_rad");
                 // The stage scores a run that ended before settling as turned around (heading π): no
                 // heading was measured then.
                 const bool measured = h && *h != std::numbers::pi;
                 v.values.push_back(measured ? *h : kNaN);
                 v.met.push_back(crossed && *crossed < 0.5 && measured && std::abs(*h) >= 1.0);
                 v.note = crossed && *crossed > 0.5 ? "it crossed" : "it did not cross";
                 if (!measured) v.note += "; the run ended before its heading was measured";
                 return v;
               }});
  t.push_back({"c.own_speed", "§3.3", "With feedback the lamprey crosses a flow faster than it swims",
               "flow_m_s over v_open_feedback_m_s (the evolved controller's own open-water speed); met when the run "
               "crossed and the ratio is > 1",
               Need::all, [](const CampaignResults& c, const Measurements&) {
                 ClaimValues v;
                 v.unit = "×";
                 const NodeResults& n = c.node("feedback");
                 if (n.finished() == 0) {
                   v.not_run = not_run_text(n);
                   return v;
                 }
                 for (const auto& r : n.runs) {
                   if (!r.best) continue;
                   const auto flow = metric(r.best->metrics, "flow_m_s"),
                              own = metric(r.best->metrics, "v_open_feedback_m_s"),
                              crossed = metric(r.best->metrics, "crossed");
                   const bool ok = flow && own && *own > 0.0;
                   v.values.push_back(ok ? *flow / *own : kNaN);
                   v.met.push_back(ok && crossed && *crossed > 0.5 && *flow > *own);
                 }
                 v.note = partial_note(n);
                 return v;
               }});
  // --- Section 4.2 and Table 1: walking ---
  t.push_back({"w.walk", "§4.2, Table 1", "All 10 runs walk",
               "the fastest forward speed over the walking levels (Table 1's max_speed_m_s); met above 0.01 m/s on at "
               "least two limbs",
               Need::all, [](const CampaignResults& c, const Measurements&) {
                 return over_walkers(
                     c, [](const Table1Row& r) { return r.evaluation.fitness.max_speed_m_s; },
                     [](const Table1Row& r, double x) { return x > 0.01 && r.evaluation.gait.limbs_used >= 2; }, "m/s",
                     3);
               }});
  t.push_back({"w.trot", "§4.2, Discussion", "The gait is a trot (most evolved CPGs)",
               "limbs used (Table 1); met when the gait analysis finds a trot at every walking level of the "
               "fitness (four limbs, left-right 0.5 ± 0.1 cycle at both girdles, fore-hind 0.5 ± 0.15)",
               Need::most, [](const CampaignResults& c, const Measurements&) {
                 return over_walkers(
                     c, [](const Table1Row& r) { return static_cast<double>(r.evaluation.gait.limbs_used); },
                     [](const Table1Row& r, double) {
                       const auto& gaits = r.evaluation.gaits;
                       return !gaits.empty() &&
                              std::all_of(gaits.begin(), gaits.end(), [](const GaitMetrics& g) { return g.trot; });
                     },
                     "limbs", 0);
               }});
  t.push_back({"w.left_right", "§4.2", "Left and right limbs are always in antiphase",
               "the larger distance of the fore and hind left-right phases from 0.5 cycle; met within 0.1 at both "
               "girdles",
               Need::all, [](const CampaignResults& c, const Measurements&) {
                 return over_walkers(
                     c, lr_distance, [](const Table1Row& r, double) { return left_right_antiphase(r); }, "cycle", 2);
               }});
  t.push_back({"w.fore_hind_anti", "§4.2, Table 1",
               "Five runs have fore and hind limbs strictly in antiphase (two more nearly)",
               "fore-hind phase (hind-left in fore-left's stride); met within 0.1 of 0.5 cycle", Need::half,
               [](const CampaignResults& c, const Measurements&) {
                 return over_walkers(
                     c, [](const Table1Row& r) { return r.evaluation.gait.fore_hind_phase; },
                     [](const Table1Row& r, double) { return r.evaluation.gait.fore_hind == "antiphase"; }, "cycle", 2);
               }});
  t.push_back({"w.fore_hind_in", "§4.2, Table 1", "Two runs (6 and 10) have fore and hind limbs in phase",
               "fore-hind phase; met within 0.1 of 0", Need::one, [](const CampaignResults& c, const Measurements&) {
                 return over_walkers(
                     c, [](const Table1Row& r) { return r.evaluation.gait.fore_hind_phase; },
                     [](const Table1Row& r, double) { return r.evaluation.gait.fore_hind == "in phase"; }, "cycle", 2);
               }});
  t.push_back(
      {"w.trunk_flexor", "§4.2", "In the antiphase solutions the anterior trunk contracts with the ipsilateral flexor",
       "over the fore-hind antiphase runs: Pearson r of the anterior trunk's and the forelimb flexors' "
       "left-minus-right outputs; met above 0.5",
       Need::all, [](const CampaignResults& c, const Measurements&) {
         ClaimValues v = over_walkers(
             c, [](const Table1Row& r) { return r.evaluation.gait.trunk_flexor_correlation; },
             [](const Table1Row& r, double) { return r.evaluation.gait.anterior_trunk_with_ipsilateral_flexor; }, "",
             2);
         if (!v.not_run.empty()) return v;
         ClaimValues anti = v;
         anti.values.clear();
         anti.met.clear();
         for (std::size_t i = 0; i < c.walking.size(); ++i)
           if (c.walking[i].evaluation.gait.fore_hind == "antiphase") {
             anti.values.push_back(v.values[i]);
             anti.met.push_back(v.met[i]);
           }
         if (anti.values.empty()) anti.note = joined("no run is fore-hind antiphase", anti.note);
         return anti;
       }});
  t.push_back({"w.speed_rises", "§4.2, Discussion", "Walking speed rises with the excitation (all runs)",
               "speed at the highest walking level minus at the lowest; met when the speed rises at every step between "
               "levels, by more than 0.01 m/s in all",
               Need::all, [](const CampaignResults& c, const Measurements&) {
                 return over_walkers(
                     c,
                     [](const Table1Row& r) -> std::optional<double> {
                       const auto& s = r.evaluation.speeds_m_s;
                       if (s.size() < 2) return std::nullopt;
                       return s.back() - s.front();
                     },
                     [](const Table1Row& r, double) {
                       const auto& s = r.evaluation.speeds_m_s;
                       for (std::size_t k = 1; k < s.size(); ++k)
                         if (!(s[k] > s[k - 1])) return false;
                       return s.back() - s.front() > 0.01;
                     },
                     "m/s", 3);
               }});
  t.push_back({"w.hind_only", "§4.2", "One run uses only the hindlimbs (hence its low fitness)",
               "the run's fitness; met by a run whose hindlimbs step and forelimbs do not", Need::one,
               [](const CampaignResults& c, const Measurements&) {
                 return over_walkers(
                     c, [](const Table1Row& r) { return r.fitness; },
                     [](const Table1Row& r, double) {
                       return !limb_used(r, 0) && !limb_used(r, 1) && limb_used(r, 2) && limb_used(r, 3);
                     },
                     "", 3);
               }});
  t.push_back({"w.top_speed", "Table 1", "The fastest runs (7 and 8) walk at 0.2# m/s",
               "max_speed_m_s (Table 1); met at 0.20-0.30 m/s", Need::one,
               [](const CampaignResults& c, const Measurements&) {
                 return over_walkers(
                     c, [](const Table1Row& r) { return r.evaluation.fitness.max_speed_m_s; },
                     [](const Table1Row&, double x) { return x >= 0.2 && x < 0.3; }, "m/s", 3);
               }});
  t.push_back({"w.ekeberg_faster", "§4.2", "Runs 1-5 (on Ekeberg's swimming controller) are slightly faster on average",
               "mean max_speed_m_s of the runs on Ekeberg's controller minus that of the runs on the evolved one; met "
               "when > 0 (one comparison)",
               Need::one, [](const CampaignResults& c, const Measurements&) {
                 ClaimValues v;
                 v.unit = "m/s";
                 v.decimals = 3;
                 double se = 0, sv = 0;
                 int ne = 0, nv = 0;
                 for (const auto& r : c.walking) {
                   (r.origin == "Ekeberg" ? se : sv) += r.evaluation.fitness.max_speed_m_s;
                   (r.origin == "Ekeberg" ? ne : nv) += 1;
                 }
                 if (ne == 0 || nv == 0) {
                   v.not_run = c.walking.empty() ? "walking: " + c.walking_missing
                                                 : "the walking runs are not on both swimming controllers";
                   return v;
                 }
                 v.values.push_back(se / ne - sv / nv);
                 v.met.push_back(se / ne > sv / nv);
                 return v;
               }});
  t.push_back(
      {"w.swim_held", "§4.2", "Swimming with the limbs held against the trunk still works",
       "each walker on scenes/salamander_swim.toml (swimming CPG excited, limb flexors held, walking CPG silent): "
       "speed; met when > 0",
       Need::all, [](const CampaignResults& c, const Measurements& m) {
         ClaimValues v = over_walkers(
             c, [](const Table1Row&) { return std::optional<double>(); },
             [](const Table1Row&, double) { return false; }, "m/s", 3);
         if (!v.not_run.empty()) return v;
         for (std::size_t i = 0; i < v.values.size() && i < m.held_swims.size(); ++i) {
           const auto s = m.held_swims[i].salamander_m_s;
           v.values[i] = s.value_or(kNaN);
           v.met[i] = s && *s > 0.0;
         }
         return v;
       }});
  t.push_back({"w.swim_slower", "§4.2", "... but about ##% slower than the lamprey (limb inertia and drag)",
               "1 − salamander / lamprey speed on the same swimming controller (scenes/lamprey_swim.toml), %; met at a "
               "two-digit slowdown (10-99 %)",
               Need::most, [](const CampaignResults& c, const Measurements& m) {
                 ClaimValues v = over_walkers(
                     c, [](const Table1Row&) { return std::optional<double>(); },
                     [](const Table1Row&, double) { return false; }, "%", 0);
                 if (!v.not_run.empty()) return v;
                 for (std::size_t i = 0; i < v.values.size() && i < m.held_swims.size(); ++i) {
                   const auto& h = m.held_swims[i];
                   if (!h.salamander_m_s || !h.lamprey_m_s || *h.lamprey_m_s <= 0.0) continue;
                   const double slow = 100.0 * (1.0 - *h.salamander_m_s / *h.lamprey_m_s);
                   v.values[i] = slow;
                   v.met[i] = slow >= 10.0 && slow < 100.0;
                 }
                 return v;
               }});
  return t;
}

std::string describe(const ClaimValues& v, std::size_t met) {
  if (!v.not_run.empty()) return v.not_run;
  std::vector<double> x;
  for (double d : v.values)
    if (std::isfinite(d)) x.push_back(d);
  const std::string unit = v.unit.empty() ? "" : (v.unit == "×" || v.unit == "%" ? v.unit : " " + v.unit);
  std::string out;
  const std::size_t n = v.values.size();
  if (n == 0) {
    out = "no run to measure";
  } else if (x.empty()) {
    out = n == 1 ? "not measurable" : "not measurable in any of " + std::to_string(n) + " runs";
  } else {
    std::sort(x.begin(), x.end());
    const std::size_t h = x.size() / 2;
    const double median = x.size() % 2 ? x[h] : 0.5 * (x[h - 1] + x[h]);
    if (x.size() == 1) {
      out = text::fixed(x[0], v.decimals) + unit;
    } else {
      out = "median " + text::fixed(median, v.decimals) + unit + " (" + text::fixed(x.front(), v.decimals) + " to " +
            text::fixed(x.back(), v.decimals) + ")";
    }
    out += n == 1 ? "" : " over " + std::to_string(n) + " runs";
    if (x.size() < n) out += " (" + std::to_string(n - x.size()) + " without a value)";
  }
  if (n > 0) out += "; met in " + std::to_string(met) + " of " + std::to_string(n);
  if (!v.note.empty()) out += "; " + v.note;
  return out;
}

}  // namespace

std::optional<double> metric(const std::vector<std::pair<std::string, double>>& metrics, std::string_view name) {
  for (const auto& [k, v] : metrics)
    if (k == name) return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
  return std::nullopt;
}

std::string need_text(Need n) {
  switch (n) {
    case Need::all:
      return "all";
    case Need::most:
      return "most";
    case Need::half:
      return "half";
    case Need::one:
      return "one";
  }
  return "?";
}

std::string verdict_text(Verdict v) {
  switch (v) {
    case Verdict::reproduced:
      return "reproduced";
    case Verdict::partly:
      return "partly";
    case Verdict::not_reproduced:
      return "not reproduced";
    case Verdict::not_run:
      return "not run";
  }
  return "?";
}

std::string verdict_rule_text() {
  return "Each claim is measured on every finished run it concerns, and each run either meets the claim's criterion "
         "(the \"how measured\" column) or not. Verdict: **reproduced** when the criterion holds in as many runs as "
         "the paper claims: all runs where the paper says all (need: all), at least 80 % of them where it says most "
         "(most), at least half where it gives half its runs (half), at least one where it speaks of one run or of "
         "its best solution (one); **partly** when it holds in at least one run but fewer than that; **not "
         "reproduced** when it holds in none; **not run** when the campaign has no finished run to measure it on.";
}

Verdict verdict_of(Need need, std::size_t met, std::size_t runs) {
  if (runs == 0) return Verdict::not_run;
  std::size_t needed = runs;
  switch (need) {
    case Need::all:
      needed = runs;
      break;
    case Need::most:
      needed = (8 * runs + 9) / 10;
      break;
    case Need::half:
      needed = (runs + 1) / 2;
      break;
    case Need::one:
      needed = 1;
      break;
  }
  if (met >= needed) return Verdict::reproduced;
  return met >= 1 ? Verdict::partly : Verdict::not_reproduced;
}

const std::vector<Claim>& claims() {
  static const std::vector<Claim> table = make_claims();
  return table;
}

std::vector<ClaimRow> evaluate_claims(const CampaignResults& results, const Measurements& m) {
  std::vector<ClaimRow> rows;
  for (const Claim& c : claims()) {
    ClaimRow r;
    r.claim = &c;
    r.values = c.measure(results, m);
    r.runs = r.values.met.size();
    r.met = static_cast<std::size_t>(std::count(r.values.met.begin(), r.values.met.end(), true));
    if (!r.values.not_run.empty())
      r.verdict = Verdict::not_run;
    else if (r.runs == 0)
      r.verdict = Verdict::not_reproduced;  // measured, but no run the claim applies to
    else
      r.verdict = verdict_of(c.need, r.met, r.runs);
    r.figure = describe(r.values, r.met);
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace animat::scenes::report
