#include "animat/tools/study.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/text.hpp"
#include "animat/scenes/trace.hpp"

namespace animat::tools {
namespace {

// A sweep has at most 100000 points of a few hundred bytes each; a run's metrics.json is a few KB.
constexpr std::uintmax_t kMaxSweepTableBytes = 256u << 20;
constexpr std::uintmax_t kMaxMetricsBytes = 16u << 20;

std::string read_input(const std::filesystem::path& file, std::uintmax_t max_bytes, const char* what) {
  try {
    return scenes::io::read_file(file, max_bytes, what);
  } catch (const scenes::io::ReadError& e) {
    throw StudyError(e.what());
  }
}

// An empty field is an absent quantity (sweep.csv); anything else must be a number.
std::optional<double> field(std::string_view text, const std::string& where) {
  text = scenes::text::trim(text);
  if (text.empty()) return std::nullopt;
  const auto v = scenes::text::parse_finite_number(text);
  if (!v) throw StudyError(where + ": malformed number '" + std::string(text) + "'");
  return v;
}

}  // namespace

std::vector<WavePoint> speed_along_wave(const std::filesystem::path& sweep_csv, double wave_bl) {
  if (!(std::isfinite(wave_bl) && wave_bl > 0.0)) throw StudyError("wave length must be > 0 body lengths");
  std::istringstream in(read_input(sweep_csv, kMaxSweepTableBytes, "sweep table"));
  const char* names[] = {"drive.global", "drive.extra", "frequency_hz", "wavelength_body_lengths",
                         "speed_m_s",    "diverged"};
  std::vector<std::size_t> col;
  std::size_t ncols = 0;
  struct Row {
    double extra, wave, f, speed;
  };
  std::map<double, std::vector<Row>> by_global;
  std::string line;
  long line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (scenes::text::trim(line).empty() || line[0] == '#') continue;
    const auto f = scenes::text::split(line, ',');
    const std::string where = sweep_csv.string() + ":" + std::to_string(line_no);
    if (col.empty()) {
      for (const char* n : names) {
        const auto it =
            std::find_if(f.begin(), f.end(), [&](std::string_view x) { return scenes::text::trim(x) == n; });
        if (it == f.end())
          throw StudyError(
              where + ": no column '" + n +
              "' (a sweep.csv of animat sweep --vary drive.global=... --vary drive.extra=... on a closed-loop scene)");
        col.push_back(static_cast<std::size_t>(it - f.begin()));
      }
      ncols = f.size();
      continue;
    }
    if (f.size() != ncols)
      throw StudyError(where + ": expected " + std::to_string(ncols) + " columns, found " + std::to_string(f.size()));
    std::optional<double> v[6];
    for (std::size_t i = 0; i < 6; ++i) v[i] = field(f[col[i]], where + ": column '" + names[i] + "'");
    if (!v[0] || !v[1]) throw StudyError(where + ": drive.global and drive.extra must be given");
    if (!v[5] || *v[5] != 0.0 || !v[2] || !v[3] || !v[4]) continue;
    by_global[*v[0]].push_back({*v[1], *v[3], *v[2], *v[4]});
  }
  if (col.empty()) throw StudyError(sweep_csv.string() + ": empty sweep table");
  std::vector<WavePoint> out;
  for (auto& [g, rows] : by_global) {
    std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.extra < b.extra; });
    for (std::size_t i = 0; i + 1 < rows.size(); ++i) {
      const Row& a = rows[i];
      const Row& b = rows[i + 1];
      if ((a.wave - wave_bl) * (b.wave - wave_bl) <= 0.0 && a.wave != b.wave) {
        const double u = (wave_bl - a.wave) / (b.wave - a.wave);
        out.push_back({g, a.extra + u * (b.extra - a.extra), a.f + u * (b.f - a.f), a.speed + u * (b.speed - a.speed)});
        break;
      }
    }
  }
  return out;
}

int longest_rising_run(const std::vector<WavePoint>& p) {
  if (p.empty()) return 0;
  int longest = 1, run = 1;
  for (std::size_t i = 1; i < p.size(); ++i) {
    run = (p[i].speed_m_s - p[i - 1].speed_m_s) * (p[i].frequency_hz - p[i - 1].frequency_hz) > 0.0 ? run + 1 : 1;
    longest = std::max(longest, run);
  }
  return longest;
}

MnShape mn_shape(const std::filesystem::path& run_dir) {
  namespace tc = scenes::trace_columns;
  const auto metrics_path = run_dir / "metrics.json";
  const std::string metrics_text = read_input(metrics_path, kMaxMetricsBytes, "metrics.json of animat simulate");
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(metrics_text);
  } catch (const nlohmann::json::exception& e) {
    throw StudyError(metrics_path.string() + ": malformed JSON: " + e.what());
  }
  MnShape out;
  double settle = 0.0;
  try {
    settle = m.at("analysis").at("settle_s").get<double>();
    out.frequency_hz = m.at("frequency_hz").is_number() ? m.at("frequency_hz").get<double>() : 0.0;
    std::ostringstream d;
    d << m.at("drive").at("global").get<double>() << "+" << m.at("drive").at("extra").get<double>();
    out.drive = d.str();
    if (m.contains("speed_m_s") && m["speed_m_s"].is_number()) out.speed_m_s = m["speed_m_s"].get<double>();
    if (m.contains("tail_amplitude_m") && m["tail_amplitude_m"].is_number())
      out.tail_amplitude_m = m["tail_amplitude_m"].get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw StudyError(metrics_path.string() + ": " + e.what());
  }
  scenes::TraceReader trace(run_dir);
  std::vector<int> joints;
  for (int j = 0; trace.find_column(tc::joint_angle(j)); ++j) joints.push_back(j);
  if (joints.empty()) throw StudyError(trace.path().string() + ": no joint columns (a closed-loop run is needed)");
  struct Cols {
    std::size_t left, right, angle;
  };
  std::vector<Cols> cols;
  for (int j : joints)
    cols.push_back({trace.column(tc::mn_left(10 * j + 9)), trace.column(tc::mn_right(10 * j + 9)),
                    trace.column(tc::joint_angle(j))});
  std::vector<double> t;
  std::vector<std::vector<double>> left(joints.size()), right(joints.size());
  while (trace.next()) {
    if (trace.time() + 1e-12 < settle) continue;
    t.push_back(trace.time());
    for (std::size_t k = 0; k < cols.size(); ++k) {
      left[k].push_back(trace.value(cols[k].left));
      right[k].push_back(trace.value(cols[k].right));
      out.peak_phi_rad = std::max(out.peak_phi_rad, std::abs(trace.value(cols[k].angle)));
    }
  }
  if (t.empty()) throw StudyError(trace.path().string() + ": no rows after analysis.settle_s");
  const auto n = static_cast<double>(t.size());
  // Whole cycles only, for the fundamental.
  std::size_t whole = 0;
  if (out.frequency_hz > 0.0) {
    const double cycles = std::floor((t.back() - t.front()) * out.frequency_hz);
    while (whole < t.size() && t[whole] - t.front() < cycles / out.frequency_hz) ++whole;
  }
  const double w = 2.0 * std::numbers::pi * out.frequency_hz;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const auto& l = left[k];
    const auto& r = right[k];
    double active = 0.0, total = 0.0, c = 0.0, s = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      active += (l[i] > 1e-9 ? 1.0 : 0.0) + (r[i] > 1e-9 ? 1.0 : 0.0);
      total += l[i] + r[i];
      if (i < whole) {
        c += (l[i] - r[i]) * std::cos(w * t[i]);
        s += (l[i] - r[i]) * std::sin(w * t[i]);
      }
    }
    out.peak += 0.5 * (*std::max_element(l.begin(), l.end()) + *std::max_element(r.begin(), r.end()));
    out.duty += 0.5 * active / n;
    out.mean += 0.5 * total / n;
    out.sum += total / n;
    if (whole > 0) out.fund += std::hypot(c, s) * 2.0 / static_cast<double>(whole);
  }
  const auto nj = static_cast<double>(joints.size());
  out.peak /= nj;
  out.duty /= nj;
  out.mean /= nj;
  out.sum /= nj;
  out.fund /= nj;
  return out;
}

}  // namespace animat::tools
