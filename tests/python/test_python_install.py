"""The package `cmake --install` puts into a prefix imports there, apart from the build tree."""
import os
import subprocess
import sys


def test_the_installed_package_imports_and_runs(tmp_path):
    site = os.environ["ANIMAT_PYTHON_INSTALLED"]
    assert os.path.isfile(os.path.join(site, "animat", "__init__.py"))
    code = ("import animat, os; assert animat.__file__.startswith(%r), animat.__file__; "
            "print(animat.simulate(os.path.join(animat.scenes_dir(), 'ekeberg_segment.toml')).metrics['oscillating'])"
            % site)
    env = dict(os.environ, PYTHONPATH=site)
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, check=True, capture_output=True,
                         text=True).stdout
    assert out.strip() == "True"
