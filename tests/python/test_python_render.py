"""Strips and plots of a Run, as files and as numpy images."""
import numpy as np
import pytest

import animat
from conftest import scene_path

pytestmark = pytest.mark.skipif(not animat._animat._has_render, reason="built without the renderer")


@pytest.fixture(scope="module")
def run():
    return animat.simulate(animat.Scene.load(scene_path("lamprey_swim.toml"), set={"analysis.settle_s": 0.5}),
                           duration=1.0)


def test_strip_image_and_file(run, tmp_path):
    image = animat.strip_image(run, width_px=400, frames=4)
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[1] == 400 and image.shape[2] == 3
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 10  # a drawing, not a blank
    animat.render_strip(run, tmp_path / "strip.png", width_px=400, frames=4)
    assert np.array_equal(animat.read_png(tmp_path / "strip.png"), image)


def test_plot_image(run, tmp_path):
    image = animat.plot_image(run, "activity", segments=[10, 50])
    assert image.ndim == 3 and image.shape[2] == 3 and image.shape[1] == 900
    animat.plot(run, "joints", tmp_path / "joints.svg")
    assert (tmp_path / "joints.svg").read_text().startswith("<?xml")
    with pytest.raises(ValueError):
        animat.plot(run, "nonsense", tmp_path / "x.png")
