"""A few-line evolution strategy on one of animat's stages: your own optimiser on animat's fitness.

Each generation samples `population` genomes around a mean (Gaussian, clipped to the genes'
[0, 1]), scores them on the stage's evaluation (the fitness `animat evolve` uses), and moves the
mean to the best quarter. Run it:

    PYTHONPATH=build/tools/python /usr/bin/python3 tools/python/examples/evolution_strategy.py \
        --stage oscillator_bio --generations 20
"""
import argparse

import numpy as np

import animat


def evolve(stage, generations=10, population=16, sigma=0.15, seed=1, threads=2):
    rng = np.random.default_rng(seed)
    mean = np.full(stage.dimension, 0.5)
    best_fitness, best_genome = -np.inf, None
    for generation in range(generations):
        genomes = np.clip(mean + sigma * rng.standard_normal((population, stage.dimension)), 0.0, 1.0)
        fitness = stage.evaluate_batch(genomes, threads=threads)["fitness"]
        order = np.argsort(-fitness, kind="stable")
        mean = genomes[order[: max(1, population // 4)]].mean(axis=0)
        if fitness[order[0]] > best_fitness:
            best_fitness, best_genome = fitness[order[0]], genomes[order[0]]
        print("generation %d: best %.6g, mean %.6g" % (generation, fitness[order[0]], fitness.mean()))
    return best_fitness, best_genome


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--stage", default="oscillator_bio", choices=animat.stage_names())
    p.add_argument("--generations", type=int, default=10)
    p.add_argument("--population", type=int, default=16)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args()
    stage = animat.Stage(a.stage)
    fitness, genome = evolve(stage, a.generations, a.population, seed=a.seed, threads=a.threads)
    print("best fitness %.17g" % fitness)
    for name, value in stage.decode(genome).items():
        print("  %s = %.6g" % (name, value))


if __name__ == "__main__":
    main()
