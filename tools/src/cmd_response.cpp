// animat response: the frequency response of the body alone. The scene's body, medium and muscles
// are driven open loop by a prescribed travelling wave of MN outputs (engine::TravellingWave: no
// CPG) over a list of frequencies; after the settle time each run is measured over whole cycles.
// This separates what the mechanics does with a burst pattern from what the CPG produces
// (docs/reproduction.md "Speed and frequency").
#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstdio>
#include <exception>
#include <memory>
#include <numbers>
#include <sstream>
#include <thread>

#include "animat/engine/drivers.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/engine/muscle.hpp"
#include "animat/scenes/locomotion.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/scene.hpp"
#include "command.hpp"
#include "scene_options.hpp"

namespace animat::tools {
namespace {

// A typo such as 1:10:1e-9 should fail, not run for hours.
constexpr std::size_t kMaxFrequencies = 1000;
// The range's stop is included when it lies within this fraction of a step of the grid.
constexpr double kGridSlack = 1e-9;

struct Options {
  SceneOptions scene;
  std::string frequencies = "1:10:0.5";
  double amplitude = 0.5;
  double lag = 0.1;
  int threads = 1;
  std::string out;
};

struct JointResponse {
  double amplitude_rad = 0.0;  // fundamental of the joint angle
  double phase_deg = 0.0;      // of that fundamental against the joint's MN wave; < 0: lags
};

struct ResponsePoint {
  double frequency_hz = 0.0;
  int cycles = 0;              // whole cycles measured after the settle time
  bool diverged = false;
  std::string reason;
  std::vector<JointResponse> joints;
  double speed_m_s = 0.0;      // head first > 0 (LocomotionTracker's definition)
  double heading_change_rad = 0.0;
  double head_amplitude_m = 0.0;
  double tail_amplitude_m = 0.0;
  double wave_speed_m_s = 0.0; // f · wavelength
  double slip = 0.0;           // speed / wave speed
};

bool parse_number(const std::string& text, double& out) {
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  in >> out;
  return !text.empty() && in && in.peek() == std::char_traits<char>::eof() && std::isfinite(out);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string::size_type start = 0;
  while (true) {
    const auto at = s.find(sep, start);
    out.push_back(trim(s.substr(start, at == std::string::npos ? std::string::npos : at - start)));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

// "START:STOP:STEP" (STOP included when on the grid) or "F1,F2,...", every value in (0, f_max].
std::vector<double> parse_frequencies(const std::string& spec, double f_max) {
  const auto bad = [&](const std::string& why) { return UserError("--frequencies " + spec + ": " + why); };
  std::vector<double> f;
  if (spec.find(':') != std::string::npos) {
    const auto parts = split(spec, ':');
    double start = 0, stop = 0, step = 0;
    if (parts.size() != 3 || !parse_number(parts[0], start) || !parse_number(parts[1], stop) ||
        !parse_number(parts[2], step))
      throw bad("a range is START:STOP:STEP, three finite numbers in Hz");
    if (!(step > 0)) throw bad("STEP must be > 0");
    if (stop < start) throw bad("STOP must be >= START");
    if ((stop - start) / step + 1 > static_cast<double>(kMaxFrequencies))
      throw bad("more than " + std::to_string(kMaxFrequencies) + " frequencies");
    const auto n = static_cast<std::size_t>(std::floor((stop - start) / step + kGridSlack)) + 1;
    for (std::size_t i = 0; i < n; ++i) f.push_back(start + static_cast<double>(i) * step);
  } else {
    for (const auto& v : split(spec, ',')) {
      double x = 0;
      if (!parse_number(v, x)) throw bad("'" + v + "' is not a finite number");
      f.push_back(x);
    }
  }
  if (f.size() > kMaxFrequencies) throw bad("more than " + std::to_string(kMaxFrequencies) + " frequencies");
  for (double x : f) {
    if (!(x > 0) || x > f_max) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%g Hz is outside (0, %g] (at most a quarter of 1 / simulation.dt_s)", x, f_max);
      throw bad(buf);
    }
  }
  return f;
}

// One open-loop run at frequency f: settle, then whole cycles. The joint angle's fundamental is
// taken against each joint's own MN wave M_L − M_R = A sin ψ_j, ψ_j = 2π(f t − j·lag): with
// φ_j ≈ a sin(ψ_j + θ), (2/T)∫φ sin ψ = a cos θ and (2/T)∫φ cos ψ = a sin θ.
ResponsePoint measure(const scenes::Scene& scene, const engine::Body& body, const Options& o, double f) {
  ResponsePoint p;
  p.frequency_hz = f;
  const double dt = scene.simulation.dt_s;
  const double settle = scene.analysis.settle_s;
  p.cycles = static_cast<int>(std::floor((scene.simulation.duration_s - settle) * f + 1e-9));
  const auto settle_steps = static_cast<long long>(std::llround(settle / dt));
  const auto measure_steps = static_cast<long long>(std::llround(p.cycles / (f * dt)));

  engine::TravellingWave wave;
  wave.frequency_hz = f;
  wave.lag_cycles_per_joint = o.lag;
  wave.trunk_amplitude = o.amplitude;
  wave.limb_amplitude = o.amplitude;
  auto mech = engine::make_mechanics(scene.backend, body, scene.medium, {}, scene.mechanics);
  scenes::LocomotionTracker tracker(settle);
  tracker.add_sample(0.0, *mech);

  const int nj = body.trunk_joint_count;
  std::vector<std::complex<double>> sum(static_cast<std::size_t>(nj));
  std::vector<double> l, r;
  engine::Actuation act;
  const double two_pi = 2.0 * std::numbers::pi;
  for (long long i = 0; i < settle_steps + measure_steps; ++i) {
    engine::travelling_wave_outputs(body, wave, mech->time_s(), l, r);
    engine::muscle_actuation(body, l, r, *mech, act);
    if (!mech->step(act, dt)) {
      p.diverged = true;
      p.reason = mech->status().reason;
      return p;
    }
    const double t = static_cast<double>(i + 1) * dt;
    if (i + 1 < settle_steps) continue;
    tracker.add_sample(t, *mech);
    if (i + 1 == settle_steps) continue;  // the window is (settle, end]: one sample per step
    for (int j = 0; j < nj; ++j) {
      const double psi = two_pi * (f * t - j * o.lag);
      sum[static_cast<std::size_t>(j)] += mech->joint_angle(j) * std::complex<double>(std::sin(psi), std::cos(psi));
    }
  }
  const double scale = 2.0 / static_cast<double>(measure_steps);
  for (const auto& s : sum) {
    const auto z = s * scale;
    p.joints.push_back({std::abs(z), std::arg(z) * 180.0 / std::numbers::pi});
  }
  const auto loco = tracker.finish();
  if (loco) {
    p.speed_m_s = loco->speed_m_s;
    p.heading_change_rad = loco->heading_change_rad;
    p.head_amplitude_m = loco->head_amplitude_m;
    p.tail_amplitude_m = loco->tail_amplitude_m;
  }
  // Joints are one link length apart, so a lag of x cycles per joint is a wave of L / x.
  const double wavelength = o.lag != 0.0 ? body.links[0].length_m / std::abs(o.lag) : 0.0;
  p.wave_speed_m_s = f * wavelength;
  p.slip = p.wave_speed_m_s > 0 ? p.speed_m_s / p.wave_speed_m_s : 0.0;
  return p;
}

std::vector<ResponsePoint> run_all(const scenes::Scene& scene, const engine::Body& body, const Options& o,
                                   const std::vector<double>& freqs) {
  const std::size_t n = freqs.size();
  std::vector<ResponsePoint> points(n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      try {
        points[i] = measure(scene, body, o, freqs[i]);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const auto nthreads = std::clamp<std::size_t>(static_cast<std::size_t>(o.threads), 1, n);
  if (nthreads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < nthreads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  // The lowest failing frequency's error, whatever the thread count.
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return points;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string response_csv(const std::vector<ResponsePoint>& points, const Options& o, int nj) {
  std::ostringstream os;
  os << "frequency_hz,amplitude,lag_cycles_per_joint,cycles,diverged,speed_m_s,wave_speed_m_s,slip,"
        "tail_amplitude_m,head_amplitude_m,heading_change_rad";
  char name[48];
  for (int j = 0; j < nj; ++j) {
    std::snprintf(name, sizeof name, ",joint%02d_amplitude_rad", j);
    os << name;
  }
  for (int j = 0; j < nj; ++j) {
    std::snprintf(name, sizeof name, ",joint%02d_phase_deg", j);
    os << name;
  }
  os << "\n";
  for (const auto& p : points) {
    os << num(p.frequency_hz) << "," << num(o.amplitude) << "," << num(o.lag) << "," << p.cycles << ","
       << (p.diverged ? 1 : 0);
    if (p.diverged) {
      os << std::string(6 + 2 * static_cast<std::size_t>(nj), ',') << "\n";
      continue;
    }
    os << "," << num(p.speed_m_s) << "," << num(p.wave_speed_m_s) << "," << num(p.slip) << ","
       << num(p.tail_amplitude_m) << "," << num(p.head_amplitude_m) << "," << num(p.heading_change_rad);
    for (const auto& j : p.joints) os << "," << num(j.amplitude_rad);
    for (const auto& j : p.joints) os << "," << num(j.phase_deg);
    os << "\n";
  }
  return os.str();
}

void print_table(const std::vector<ResponsePoint>& points, int nj) {
  std::printf("%6s %8s %6s %7s |", "f_Hz", "speed", "slip", "tail_mm");
  for (int j = 0; j < nj; ++j) std::printf(" %5s", ("a" + std::to_string(j)).c_str());
  std::printf(" | %6s %6s %6s\n", "ph0", ("ph" + std::to_string(nj / 2)).c_str(), ("ph" + std::to_string(nj - 1)).c_str());
  for (const auto& p : points) {
    if (p.diverged) {
      std::printf("%6.2f DIVERGED: %s\n", p.frequency_hz, p.reason.c_str());
      continue;
    }
    std::printf("%6.2f %8.4f %6.3f %7.2f |", p.frequency_hz, p.speed_m_s, p.slip, 1000.0 * p.tail_amplitude_m);
    for (const auto& j : p.joints) std::printf(" %5.3f", j.amplitude_rad);
    std::printf(" | %6.1f %6.1f %6.1f\n", p.joints.front().phase_deg, p.joints[static_cast<std::size_t>(nj / 2)].phase_deg,
                p.joints.back().phase_deg);
  }
}

int run(const Options& o) {
  const scenes::Scene scene = load_scene(o.scene);
  if (!scene.closed_loop())
    throw UserError(o.scene.scene + ": body.kind = none: the response needs a body (lamprey or salamander)");
  if (!(o.amplitude >= 0.0 && o.amplitude <= 1.0))
    throw UserError("--amplitude " + num(o.amplitude) + ": must be in [0, 1] (MN outputs are in [0, 1])");
  if (!(o.lag >= -1.0 && o.lag <= 1.0) || o.lag == 0.0)
    throw UserError("--lag " + num(o.lag) + ": must be in [-1, 1] cycles per joint and not 0");
  const auto freqs = parse_frequencies(o.frequencies, 0.25 / scene.simulation.dt_s);
  const double window = scene.simulation.duration_s - scene.analysis.settle_s;
  for (double f : freqs)
    if (window * f < 1.0 - 1e-9)
      throw UserError("--frequencies: " + num(f) + " Hz has no whole cycle between analysis.settle_s = " +
                      num(scene.analysis.settle_s) + " s and simulation.duration_s = " +
                      num(scene.simulation.duration_s) + " s");
  const engine::Body body = engine::build_body(scene.body);
  const int nj = body.trunk_joint_count;
  if (nj < 1) throw UserError(o.scene.scene + ": the body has no trunk joint");

  const std::filesystem::path dir = o.out;
  const scenes::DirectoryLock lock = scenes::lock_output_directory(dir);
  const double wavelength_bl = 1.0 / (std::abs(o.lag) * body.trunk_link_count);
  std::printf("response %s: %zu frequenc%s, MN amplitude %g, lag %g cycles/joint (wave %.3g body lengths%s), "
              "%s backend, settle %g s, %d thread%s\n",
              o.scene.scene.c_str(), freqs.size(), freqs.size() == 1 ? "y" : "ies", o.amplitude, o.lag, wavelength_bl,
              o.lag < 0 ? ", tail to head" : "", engine::to_string(scene.backend), scene.analysis.settle_s, o.threads,
              o.threads == 1 ? "" : "s");
  std::fflush(stdout);
  const auto points = run_all(scene, body, o, freqs);
  scenes::write_file_atomically(dir / "response.csv", response_csv(points, o, nj));
  print_table(points, nj);
  std::printf("(speed m/s head first; slip = speed / (f * wavelength); aJ = joint J's amplitude, rad; phJ = its\n"
              " phase against its MN wave, deg, < 0 lags)\nwrote %s/response.csv\n",
              o.out.c_str());
  return 0;
}

const RegisterCommand registration{Command{
    "response",
    "Frequency response of the body: drive it open loop with a prescribed MN travelling wave over a list "
    "of frequencies and write response.csv",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<Options>();
      add_scene_options(sub, o->scene,
                        "Scene file (TOML) giving the body, medium, muscles, backend, dt, duration and settle "
                        "time, e.g. scenes/lamprey_swim.toml; its network and drive are not used",
                        "Override a scene key, e.g. --set muscle.trunk.beta=6e-4 or --set simulation.dt_s=2e-4");
      sub.add_option("--frequencies", o->frequencies,
                     "Drive frequencies in Hz: START:STOP:STEP (STOP included) or F1,F2,... (default 1:10:0.5)")
          ->type_name("HZ");
      sub.add_option("--amplitude", o->amplitude,
                     "MN output amplitude A in [0, 1]: left MN = A max(0, sin), right MN = A max(0, -sin) (default 0.5)")
          ->type_name("A");
      sub.add_option("--lag", o->lag,
                     "Phase lag between neighbouring joints, cycles; 0.1 = one wave per 10-link body, head to tail "
                     "(default 0.1)")
          ->type_name("CYCLES");
      sub.add_option("--threads", o->threads, "Worker threads, one frequency each at a time (default 1)")
          ->check(CLI::Range(1, 256))
          ->type_name("N");
      sub.add_option("--out", o->out, "Output directory, created if missing")->required()->type_name("DIR");
      sub.footer(
          "Each frequency is its own run from a straight body at rest, stepped at simulation.dt_s on the scene's\n"
          "backend: joint j's left MN is A max(0, sin 2pi(f t - j lag)), its right MN the other half cycle\n"
          "(engine TravellingWave; limbs, if any, trot). The scene's CPG and drive play no part. After\n"
          "analysis.settle_s the run lasts the largest whole number of cycles that fits in simulation.duration_s.\n"
          "Over those cycles: each joint's amplitude and phase (the fundamental Fourier component of the joint\n"
          "angle against its MN wave M_L - M_R = A sin 2pi(f t - j lag); phase in (-180, 180] degrees, < 0: the\n"
          "joint lags, so a lag beyond 180 shows as a positive phase), and, as in\n"
          "metrics.json, the head-first speed of the centre of mass, the head and tail lateral amplitudes and the\n"
          "heading change. wave speed = f * link length / lag; slip = speed / wave speed.\n"
          "response.csv has one row per frequency: frequency_hz, amplitude, lag_cycles_per_joint, cycles,\n"
          "diverged, speed_m_s, wave_speed_m_s, slip, tail_amplitude_m, head_amplitude_m, heading_change_rad,\n"
          "jointJJ_amplitude_rad (JJ = 00 ...), jointJJ_phase_deg (empty when diverged; 17 digits).\n"
          "Results do not depend on --threads.\n"
          "Exit status: 0 on success (also when runs diverged: the table says so), 1 on bad input or a write\n"
          "error (an earlier response.csv in DIR is left intact), 2 on usage errors.");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace animat::tools
