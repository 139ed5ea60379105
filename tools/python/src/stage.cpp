// animat.Stage: one stage of the staged evolution as a fitness function (scenes/problem.hpp), for
// a user's own optimiser; animat.read_genome: best.json.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <memory>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/problem.hpp"
#include "animat/scenes/problem.hpp"

namespace animat::python {
namespace {

// A text file's contents through Python (its errors name the file).
std::string read_text(const py::object& path) {
  return py::module_::import("pathlib").attr("Path")(path).attr("read_text")("utf-8").cast<std::string>();
}

class Stage {
 public:
  explicit Stage(scenes::StageSpec spec)
      : spec_(std::move(spec)), genes_(scenes::stage_genes(spec_)), problem_(scenes::make_stage_problem(spec_)) {}

  const scenes::StageSpec& spec() const { return spec_; }
  const std::vector<scenes::GeneSpec>& genes() const { return genes_; }
  const ga::Problem& problem() const { return *problem_; }

  // The GA's rule: a failed evaluation scores the problem's worst fitness.
  ga::EvaluationResult scored(ga::EvaluationResult r) const {
    if (r.failed) r.fitness = problem_->worst_fitness();
    return r;
  }

  ga::Genome check(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) const {
    if (a.ndim() != 1 || static_cast<std::size_t>(a.size()) != genes_.size())
      throw py::value_error(spec_.stage + ": a genome has " + std::to_string(genes_.size()) + " genes, not shape " +
                            py::str(a.attr("shape")).cast<std::string>());
    ga::Genome g(a.data(), a.data() + a.size());
    check_genes(g, 0);
    return g;
  }
  void check_genes(const ga::Genome& g, std::size_t row) const {
    for (std::size_t i = 0; i < g.size(); ++i)
      if (!(g[i] >= ga::kGeneMin && g[i] <= ga::kGeneMax))
        throw py::value_error(spec_.stage + ": genome " + std::to_string(row) + ", gene " + std::to_string(i) + " (" +
                              genes_[i].name + ") = " + ga::exact_text(g[i]) + " is outside [0, 1]");
  }

 private:
  scenes::StageSpec spec_;
  std::vector<scenes::GeneSpec> genes_;
  std::unique_ptr<ga::Problem> problem_;
};

py::dict result_dict(const ga::EvaluationResult& r) {
  py::dict metrics;
  for (const auto& [name, v] : r.metrics) metrics[py::str(name)] = v;
  py::dict d;
  d["fitness"] = r.fitness;
  d["metrics"] = metrics;
  d["failed"] = r.failed;
  d["failure"] = r.failure_reason;
  return d;
}

py::list gene_list(const std::vector<scenes::GeneSpec>& genes) {
  py::list out;
  for (const auto& g : genes) {
    py::dict d;
    d["name"] = g.name;
    d["target"] = g.target;
    d["min"] = g.min;
    d["max"] = g.max;
    d["unit"] = g.unit;
    out.append(d);
  }
  return out;
}

py::array_t<double> genome_array(const ga::Genome& g) {
  py::array_t<double> a(static_cast<py::ssize_t>(g.size()));
  std::copy(g.begin(), g.end(), a.mutable_data());
  return a;
}

py::dict genome_dict(const scenes::GenomeFile& f) {
  py::dict metrics;
  for (const auto& [name, v] : f.metrics) metrics[py::str(name)] = v;
  py::dict d;
  d["stage"] = f.stage;
  d["genome"] = genome_array(f.genome);
  d["fitness"] = f.fitness;
  d["metrics"] = metrics;
  d["failed"] = f.failed;
  d["failure"] = f.failure;
  d["seed"] = f.seed;
  d["generation"] = f.generation;
  d["genes"] = gene_list(f.genes);
  return d;
}

}  // namespace

void bind_stage(py::module_& m) {
  m.def("stage_names", &scenes::stage_names, "The stages, in evolution order (docs/evolution.md).");
  m.def(
      "read_genome",
      [](const py::object& path) {
        const std::string name = py::str(path).cast<std::string>();
        return genome_dict(scenes::GenomeFile::from_json(read_text(path), name));
      },
      py::arg("path"),
      "best.json of `animat evolve`, validated: stage, genome (numpy, genes in [0, 1]), fitness, metrics, failed, "
      "failure, seed, generation, genes. Raises SceneError naming the file and field.");

  py::class_<Stage, std::shared_ptr<Stage>>(
      m, "Stage",
      "One stage of the staged evolution as a fitness function (docs/evolution.md, section 2): the evaluation "
      "`animat evolve --stage` scores, for an optimiser of your own. Genomes are the GA's gene vectors, each "
      "gene in [0, 1] (best.json's `genome`); decode() gives the model values.")
      .def(py::init([](const std::string& stage, const py::object& from_, const py::object& scene,
                       const py::object& set, const std::map<std::string, double>& settings) {
             scenes::StageSpec spec;
             spec.stage = stage;
             spec.stage_settings = settings;
             if (!scene.is_none()) {
               spec.scene_toml = read_text(scene);
               spec.scene_name = py::str(scene).cast<std::string>();
             }
             spec.overrides = override_list(set);
             if (!from_.is_none()) {
               spec.from_genome_json = read_text(from_);
               scenes::GenomeFile::from_json(spec.from_genome_json, py::str(from_).cast<std::string>());
             }
             return std::make_shared<Stage>(std::move(spec));
           }),
           py::arg("stage"), py::kw_only(), py::arg("from_") = py::none(), py::arg("scene") = py::none(),
           py::arg("set") = py::none(), py::arg("settings") = std::map<std::string, double>{},
           "The stage as `animat evolve --stage STAGE [--from BEST_JSON] [--scene FILE] [--set K=V ...] "
           "[--setting NAME=VALUE ...]` builds it; settings: {name: value} (docs/evolution.md section 2). "
           "Raises SceneError.")
      .def_static(
          "of",
          [](const py::object& best_json) {
            const auto f = scenes::GenomeFile::from_json(read_text(best_json), py::str(best_json).cast<std::string>());
            return std::make_shared<Stage>(f.spec);
          },
          py::arg("best_json"), "The stage a best.json was evolved on (its own spec), to re-score its genome.")
      .def_property_readonly("name", [](const Stage& s) { return s.spec().stage; })
      .def_property_readonly(
          "genes", [](const Stage& s) { return gene_list(s.genes()); },
          "Each gene's name, target (the scene key it sets), min, max and unit.")
      .def_property_readonly("dimension", [](const Stage& s) { return s.genes().size(); })
      .def_property_readonly(
          "worst_fitness", [](const Stage& s) { return s.problem().worst_fitness(); },
          "The fitness of a failed evaluation.")
      .def_property_readonly(
          "ga_defaults",
          [](const Stage& s) {
            const auto p = scenes::stage_ga_defaults(s.spec().stage);
            py::dict d;
            d["population"] = p.population;
            d["children"] = p.children;
            d["p_xover"] = p.p_xover;
            d["p_mut"] = p.p_mut;
            d["mutation_range"] = p.mutation_range;
            d["generations"] = p.generations;
            d["selection_pressure"] = p.selection_pressure;
            return d;
          },
          "`animat evolve`'s GA parameters for this stage.")
      .def(
          "decode",
          [](const Stage& s, const py::array_t<double, py::array::c_style | py::array::forcecast>& genome) {
            const ga::Genome g = s.check(genome);
            py::dict d;
            for (std::size_t i = 0; i < g.size(); ++i) d[py::str(s.genes()[i].name)] = s.genes()[i].value(g[i]);
            return d;
          },
          py::arg("genome"), "The named model values of a genome: min + gene · (max − min) per gene.")
      .def(
          "evaluate",
          [](const Stage& s, const py::array_t<double, py::array::c_style | py::array::forcecast>& genome) {
            const ga::Genome g = s.check(genome);
            ga::EvaluationResult r;
            {
              py::gil_scoped_release release;
              r = s.scored(ga::evaluate_guarded(s.problem(), g));
            }
            return result_dict(r);
          },
          py::arg("genome"),
          "Scores one genome: {fitness, metrics, failed, failure}. A failed evaluation (a run that cannot be built "
          "or diverged) scores worst_fitness, as in the GA.")
      .def(
          "evaluate_batch",
          [](const Stage& s, const py::array_t<double, py::array::c_style | py::array::forcecast>& genomes,
             std::size_t threads) {
            if (genomes.ndim() != 2 || static_cast<std::size_t>(genomes.shape(1)) != s.genes().size())
              throw py::value_error(s.spec().stage + ": genomes have shape (n, " + std::to_string(s.genes().size()) +
                                    ")");
            if (threads < 1) throw py::value_error("threads must be >= 1");
            const auto n = static_cast<std::size_t>(genomes.shape(0));
            const std::size_t d = s.genes().size();
            std::vector<ga::Genome> batch(n);
            for (std::size_t i = 0; i < n; ++i) {
              batch[i].assign(genomes.data() + i * d, genomes.data() + (i + 1) * d);
              s.check_genes(batch[i], i);
            }
            std::vector<ga::EvaluationResult> results;
            {
              py::gil_scoped_release release;
              ga::ThreadPoolEvaluator evaluator(threads);
              results = evaluator.evaluate(s.problem(), batch);
              for (auto& r : results) r = s.scored(std::move(r));
            }
            py::array_t<double> fitness(static_cast<py::ssize_t>(n));
            py::array_t<bool> failed(static_cast<py::ssize_t>(n));
            py::list failures;
            py::dict metrics;
            for (std::size_t i = 0; i < n; ++i) {
              fitness.mutable_at(static_cast<py::ssize_t>(i)) = results[i].fitness;
              failed.mutable_at(static_cast<py::ssize_t>(i)) = results[i].failed;
              failures.append(results[i].failure_reason);
              for (const auto& [name, v] : results[i].metrics) {
                py::str key(name);
                if (!metrics.contains(key)) {
                  py::array_t<double> col(static_cast<py::ssize_t>(n));
                  std::fill(col.mutable_data(), col.mutable_data() + n, std::nan(""));
                  metrics[key] = col;
                }
                metrics[key].cast<py::array_t<double>>().mutable_at(static_cast<py::ssize_t>(i)) = v;
              }
            }
            py::dict out;
            out["fitness"] = fitness;
            out["failed"] = failed;
            out["failure"] = failures;
            out["metrics"] = metrics;
            return out;
          },
          py::arg("genomes"), py::arg("threads") = 1,
          "Scores a batch, shape (n, dimension), on `threads` threads (the GA's evaluator): {fitness, failed, failure, "
          "metrics: {name: array}} in input order, the same whatever the thread count. The GIL is released.");
}

}  // namespace animat::python
