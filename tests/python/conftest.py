"""Shared fixtures of the Python module's tests: where the source tree and the animat command are.

CTest runs these with PYTHONPATH set to the build tree's package (tests/CMakeLists.txt) and
ANIMAT_SOURCE_DIR / ANIMAT_BINARY naming the checkout and the command."""
import json
import os
import subprocess
import threading
import time

import pytest

SOURCE_DIR = os.environ.get("ANIMAT_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
SCENES = os.path.join(SOURCE_DIR, "scenes")
GENOMES = os.path.join(SCENES, "genomes")


def scene_path(name):
    return os.path.join(SCENES, name)


@pytest.fixture(scope="session")
def animat_binary():
    path = os.environ.get("ANIMAT_BINARY")
    if not path or not os.path.exists(path):
        pytest.fail("ANIMAT_BINARY does not name the animat command (set by CTest)")
    return path


@pytest.fixture(scope="session")
def simulate_cli(animat_binary, tmp_path_factory):
    """Runs `animat simulate` once per argument list; returns (metrics dict, trace.csv lines)."""
    cache = {}

    def run(*args):
        if args not in cache:
            out = tmp_path_factory.mktemp("cli")
            subprocess.run([animat_binary, "simulate", *args, "--out", str(out)], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            with open(out / "metrics.json") as f:
                metrics = json.load(f)
            with open(out / "trace.csv") as f:
                lines = f.read().splitlines()
            cache[args] = (metrics, lines)
        return cache[args]

    return run


def ticks_while(work):
    """Runs work() on a thread and counts how often this thread gets to run meanwhile (1 ms
    sleeps). A call that held the GIL throughout would leave it at one or two."""
    started = threading.Event()

    def run():
        started.set()
        work()

    t = threading.Thread(target=run)
    t.start()
    started.wait()
    ticks = 0
    while t.is_alive():
        ticks += 1
        time.sleep(0.001)
    t.join()
    return ticks
