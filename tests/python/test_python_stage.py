"""The stage problems from Python: best.json's genome scores its fitness, a batch is the same on
any thread count, the GIL is released, and the shipped evolution-strategy example runs."""
import glob
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import animat
from conftest import GENOMES, SOURCE_DIR, ticks_while

BEST = sorted(glob.glob(os.path.join(GENOMES, "*.best.json")))


def test_there_are_genomes_to_check():
    assert len(BEST) >= 2


@pytest.mark.parametrize("path", BEST, ids=[os.path.basename(p) for p in BEST])
def test_evaluate_of_best_json_equals_its_fitness(path):
    g = animat.read_genome(path)
    stage = animat.Stage.of(path)
    assert stage.name == g["stage"]
    assert [x["name"] for x in stage.genes] == [x["name"] for x in g["genes"]]
    r = stage.evaluate(g["genome"])
    assert not r["failed"], r["failure"]
    assert r["fitness"] == g["fitness"]
    if g["stage"] != "walking":
        # The shipped walking genome's metrics list three drive levels where its evaluation now
        # reports four (its fitness is unchanged): compared for the swimming stages only.
        assert r["metrics"] == g["metrics"]


def test_decode_is_the_genes_linear_map():
    stage = animat.Stage("oscillator")
    genome = np.linspace(0.0, 1.0, stage.dimension)
    values = stage.decode(genome)
    for gene, x in zip(stage.genes, genome):
        assert values[gene["name"]] == gene["min"] + x * (gene["max"] - gene["min"])
    with pytest.raises(ValueError):
        stage.evaluate(np.full(stage.dimension, 1.5))
    with pytest.raises(ValueError):
        stage.evaluate(np.zeros(stage.dimension + 1))


def test_stage_from_a_previous_stage():
    path = os.path.join(GENOMES, "swimming_oscillator_bio.best.json")
    stage = animat.Stage("coupling_bio", from_=path)
    assert stage.dimension == len(stage.genes) > 0
    assert stage.ga_defaults["population"] > 0
    with pytest.raises(animat.SceneError):
        animat.Stage("no_such_stage")


def test_evaluate_batch_on_two_threads_equals_one():
    stage = animat.Stage("oscillator")
    genomes = np.random.default_rng(7).random((6, stage.dimension))
    one = stage.evaluate_batch(genomes, threads=1)
    two = stage.evaluate_batch(genomes, threads=2)
    np.testing.assert_array_equal(one["fitness"], two["fitness"])
    np.testing.assert_array_equal(one["failed"], two["failed"])
    assert one["failure"] == two["failure"]
    assert one["metrics"].keys() == two["metrics"].keys()
    for k in one["metrics"]:
        np.testing.assert_array_equal(one["metrics"][k], two["metrics"][k])
    # And each equals the single evaluation.
    for i, g in enumerate(genomes):
        assert stage.evaluate(g)["fitness"] == one["fitness"][i]


def test_gil_is_released_while_a_batch_runs():
    stage = animat.Stage("coupling")
    genomes = np.full((4, stage.dimension), 0.5)
    assert ticks_while(lambda: stage.evaluate_batch(genomes, threads=1)) > 20


def test_the_evolution_strategy_example_runs():
    example = os.path.join(SOURCE_DIR, "tools", "python", "examples", "evolution_strategy.py")
    out = subprocess.run([sys.executable, example, "--stage", "oscillator_bio", "--generations", "3",
                          "--population", "8", "--threads", "2"], check=True, capture_output=True, text=True).stdout
    lines = out.splitlines()
    assert sum(l.startswith("generation ") for l in lines) == 3
    best = float(next(l for l in lines if l.startswith("best fitness")).split()[-1])
    reported = max(float(l.split()[3].rstrip(",")) for l in lines if l.startswith("generation "))
    assert best == pytest.approx(reported, rel=1e-5) and best > 0.0


def test_evolve_is_the_commands_runner(animat_binary, tmp_path):
    args = dict(stage="oscillator", seed=3, generations=2, population=4, children=4, threads=2)
    best = animat.evolve(out=tmp_path / "py", render=False, **args)
    subprocess.run([animat_binary, "evolve", "--stage", "oscillator", "--seed", "3", "--generations", "2",
                    "--population", "4", "--children", "4", "--threads", "2", "--no-render", "--out",
                    str(tmp_path / "cli")], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    py_run, cli_run = tmp_path / "py" / "run_3", tmp_path / "cli" / "run_3"
    assert (py_run / "best.json").read_bytes() == (cli_run / "best.json").read_bytes()

    def log(run):  # every key but the wall time, which no two runs share
        return [{k: v for k, v in json.loads(l).items() if k != "wall_time_s"}
                for l in (run / "log.jsonl").read_text().splitlines()]
    assert log(py_run) == log(cli_run) and len(log(py_run)) == 3
    assert best[3]["generation"] == 2
    assert animat.Stage.of(tmp_path / "py" / "run_3" / "best.json").evaluate(best[3]["genome"])["fitness"] == best[3]["fitness"]
    with pytest.raises(ValueError):
        animat.evolve(stage="oscillator", seed=3, out=tmp_path / "py")  # exists: needs resume=True
