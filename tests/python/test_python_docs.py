"""docs/python.md's first session runs as written (from a checkout: scenes/ relative paths)."""
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def test_the_first_session_of_the_guide_runs(tmp_path):
    text = open(os.path.join(SOURCE_DIR, "docs", "python.md")).read()
    session = re.search(r"## A first session.*?```python\n(.*?)```", text, re.S).group(1)
    os.symlink(os.path.join(SOURCE_DIR, "scenes"), tmp_path / "scenes")
    (tmp_path / "session.py").write_text("import matplotlib\nmatplotlib.use('Agg')\n" if _has_matplotlib() else "")
    with open(tmp_path / "session.py", "a") as f:
        f.write(session)
    out = subprocess.run([sys.executable, "session.py"], cwd=tmp_path, check=True, capture_output=True,
                         text=True).stdout.splitlines()
    assert (tmp_path / "strip.png").exists() and (tmp_path / "activity.png").exists()
    fitness, best = out[2].split()
    assert fitness == best  # the genome scores its best.json fitness
    assert float(out[-1]) > 0.0  # the turn to the left


def _has_matplotlib():
    try:
        import matplotlib  # noqa: F401
        return True
    except ImportError:
        return False
