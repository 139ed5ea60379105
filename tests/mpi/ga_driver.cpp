// A small evolution job on the GA's test problems, for the MPI tests and benchmark: the same
// program runs with or without mpirun, evaluating on an MpiEvaluator when launched by mpirun and
// on a ThreadPoolEvaluator otherwise, and writes what a run directory of `animat evolve` holds
// that the tests compare (log.jsonl, best.json, checkpoint), all through write-then-rename.
//
//   mpi_ga_driver --out DIR [--seed N] [--generations G] [--population P] [--children C]
//                 [--threads T] [--dimension D] [--faulty] [--sleep-us U] [--stop-after K]
//                 [--resume]
//
// Every rank writes DIR/rank<r>.pid (so a test can kill one). --sleep-us makes each evaluation
// last U µs longer (results unchanged) so a job can be killed mid-run; --stop-after K ends the
// job cleanly after the checkpoint of generation K, as if it had been stopped there.
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/evaluator.hpp"
#include "animat/ga/mpi/evaluator.hpp"
#include "animat/scenes/output.hpp"
#include "ga_test_problems.hpp"

namespace {

using namespace animat::ga;
namespace fs = std::filesystem;

volatile std::sig_atomic_t g_signal = 0;
struct StopRequested {};
extern "C" void on_signal(int s) { g_signal = s; }

// The sphere (or the faulty sphere), described as plain data so a worker can rebuild it.
class DescribedProblem final : public Problem {
 public:
  explicit DescribedProblem(const std::string& data) : data_(data) {
    std::istringstream in(data);
    std::string key;
    std::size_t dimension = 0;
    int faulty = 0;
    if (!(in >> key >> dimension) || key != "dimension" || !(in >> key >> faulty) || key != "faulty" ||
        !(in >> key >> sleep_us_) || key != "sleep_us" || dimension == 0)
      throw std::invalid_argument("test problem: cannot read '" + data + "'");
    if (faulty != 0)
      inner_ = std::make_unique<test_problems::FaultyProblem>(0.1);
    else
      inner_ = std::make_unique<test_problems::SphereProblem>(dimension);
  }
  std::size_t dimension() const override { return inner_->dimension(); }
  EvaluationResult evaluate(std::span<const double> genome) const override {
    if (sleep_us_ > 0) std::this_thread::sleep_for(std::chrono::microseconds(sleep_us_));
    return inner_->evaluate(genome);
  }
  double worst_fitness() const override { return inner_->worst_fitness(); }
  std::optional<ProblemDescription> describe() const override { return ProblemDescription{"test.sphere", data_}; }

 private:
  std::string data_;
  long sleep_us_ = 0;
  std::unique_ptr<Problem> inner_;
};

std::string number(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string log_line(const GenerationStats& s, double wall) {
  return "{\"generation\":" + std::to_string(s.generation) + ",\"best_fitness\":" + number(s.best_fitness) +
         ",\"mean_fitness\":" + number(s.mean_fitness) + ",\"worst_fitness\":" + number(s.worst_fitness) +
         ",\"evaluations\":" + std::to_string(s.evaluations) + ",\"failures\":" + std::to_string(s.failures) +
         ",\"wall_time_s\":" + number(wall) + "}\n";
}

std::string best_json(const GeneticAlgorithm& ga) {
  const Individual& b = ga.best();
  std::string out = "{\"generation\":" + std::to_string(ga.generation()) + ",\"fitness\":" + number(b.result.fitness) +
                    ",\"genome\":[";
  for (std::size_t k = 0; k < b.genome.size(); ++k) {
    if (k > 0) out += ',';
    out += number(b.genome[k]);
  }
  out += "],\"metrics\":{";
  for (std::size_t k = 0; k < b.result.metrics.size(); ++k) {
    if (k > 0) out += ',';
    out += quoted(b.result.metrics[k].first) + ":" + number(b.result.metrics[k].second);
  }
  out += "},\"failed\":" + std::string(b.result.failed ? "true" : "false") +
         ",\"failure_reason\":" + quoted(b.result.failure_reason) + "}\n";
  return out;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Options {
  fs::path out;
  GaParameters ga;
  std::size_t threads = 1;
  std::size_t dimension = 6;
  int faulty = 0;
  long sleep_us = 0;
  long stop_after = -1;  // -1: never
  bool resume = false;
};

Options parse(int argc, char** argv) {
  Options o;
  o.ga.population = 12;
  o.ga.children = 10;
  o.ga.generations = 8;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--out")
      o.out = value();
    else if (a == "--seed")
      o.ga.seed = std::stoull(value());
    else if (a == "--generations")
      o.ga.generations = std::stoul(value());
    else if (a == "--population")
      o.ga.population = std::stoul(value());
    else if (a == "--children")
      o.ga.children = std::stoul(value());
    else if (a == "--threads")
      o.threads = std::stoul(value());
    else if (a == "--dimension")
      o.dimension = std::stoul(value());
    else if (a == "--faulty")
      o.faulty = 1;
    else if (a == "--sleep-us")
      o.sleep_us = std::stol(value());
    else if (a == "--stop-after")
      o.stop_after = std::stol(value());
    else if (a == "--resume")
      o.resume = true;
    else
      throw std::invalid_argument("unknown option " + a);
  }
  if (o.out.empty()) throw std::invalid_argument("--out is required");
  return o;
}

int run(const Options& o, const animat::ga::mpi::Session& session) {
  animat::scenes::ensure_directory(o.out);
  animat::scenes::write_file_atomically(o.out / ("rank" + std::to_string(session.rank()) + ".pid"),
                                        std::to_string(getpid()) + "\n");
  const std::string data = "dimension " + std::to_string(o.dimension) + " faulty " + std::to_string(o.faulty) +
                           " sleep_us " + std::to_string(o.sleep_us);
  if (session.rank() != 0) {
    const animat::ga::mpi::FactoryRegistry factories{
        {"test.sphere", [](const std::string& d) { return std::make_unique<DescribedProblem>(d); }}};
    animat::ga::mpi::serve(session, factories, o.threads);
    return 0;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::unique_ptr<Evaluator> evaluator;
  if (session.active()) {
    auto e = std::make_unique<animat::ga::mpi::MpiEvaluator>(session, o.threads);
    e->set_interrupt_check([] { return g_signal != 0; });
    evaluator = std::move(e);
  } else {
    evaluator = std::make_unique<ThreadPoolEvaluator>(o.threads);
  }
  std::cout << "mpi_ga_driver: evaluating on " << evaluator->description() << std::endl;
  const DescribedProblem problem(data);

  const fs::path log_path = o.out / "log.jsonl", best_path = o.out / "best.json",
                 checkpoint_path = o.out / "checkpoint";
  GeneticAlgorithm ga(o.ga);
  std::string log;
  if (o.resume) {
    ga = GeneticAlgorithm::from_checkpoint(read_file(checkpoint_path));
    ga.set_generations(std::max(ga.generation(), o.ga.generations));
    // Lines the log got ahead of the checkpoint (a kill between the two renames) are dropped.
    std::istringstream in(fs::exists(log_path) ? read_file(log_path) : "");
    for (std::string line; std::getline(in, line);) {
      const std::size_t g = std::stoul(line.substr(line.find(':') + 1));
      if (g <= ga.generation()) log += line + "\n";
    }
    std::cout << "mpi_ga_driver: resuming from generation " << ga.generation() << std::endl;
  }
  const auto start = std::chrono::steady_clock::now();
  auto after = [&](const GeneticAlgorithm& g, const GenerationStats& s) {
    log += log_line(s, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    animat::scenes::PendingFile l(log_path, log), b(best_path, best_json(g)), c(checkpoint_path, g.checkpoint());
    animat::scenes::commit_together({&l, &b, &c});
    if (o.stop_after >= 0 && s.generation == static_cast<std::size_t>(o.stop_after)) throw StopRequested{};
  };
  try {
    if (!ga.initialised()) after(ga, ga.init(problem, *evaluator));
    while (!ga.finished()) after(ga, ga.step_generation(problem, *evaluator));
  } catch (const animat::ga::mpi::MpiError& e) {
    if (g_signal == 0) throw;
    std::cerr << "mpi_ga_driver: stopped by signal " << g_signal << " (" << e.what()
              << "); the checkpoint of generation " << ga.generation() << " is the last" << std::endl;
    std::_Exit(128 + g_signal);  // mpirun is ending the job; the other ranks are being killed
  } catch (const StopRequested&) {
    std::cout << "mpi_ga_driver: stopped after generation " << ga.generation() << std::endl;
    return 0;
  }
  std::cout << "mpi_ga_driver: finished at generation " << ga.generation() << ", best fitness "
            << number(ga.best().result.fitness) << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "mpi_ga_driver: " << e.what() << "\n";
    return 2;
  }
  try {
    animat::ga::mpi::Session session;
    try {
      return run(o, session);
    } catch (const std::exception& e) {
      std::cerr << "mpi_ga_driver: rank " << session.rank() << ": " << e.what() << std::endl;
      if (session.size() > 1) session.abort(1);
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "mpi_ga_driver: " << e.what() << std::endl;
    return 1;
  }
}
