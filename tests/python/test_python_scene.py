"""Scenes from Python: loading with overrides, the key schema, errors as animat.SceneError."""
import pytest

import animat
from conftest import scene_path


def test_load_applies_overrides_and_with_copies():
    s = animat.Scene.load(scene_path("lamprey_swim.toml"), set={"drive.global": 0.5, "drive.extra_segments": 3})
    assert s["drive.global"] == "0.5"
    assert s["drive.extra_segments"] == "3"
    assert s.closed_loop and s.body == "lamprey"
    t = s.with_({"drive.asymmetry": 0.05, "mechanics.backend": "reference"})
    assert t["drive.asymmetry"] == "0.05" and t.backend == "reference"
    assert s["drive.asymmetry"] == "0" and s.backend == "ode"  # the original is unchanged
    assert s.with_(["drive.global=0.7"])["drive.global"] == "0.7"


def test_keys_have_units_and_ranges():
    keys = {k["key"]: k for k in animat.keys()}
    assert keys["drive.global"]["unit"] == "-"
    assert keys["drive.global"]["range"] == "[0, 10]"
    assert keys["simulation.dt_s"]["unit"] == "s"
    assert all(k["type"] and k["range"] is not None for k in keys.values())
    # A scene's own keys give its values.
    own = {k["key"]: k for k in animat.keys(animat.Scene.load(scene_path("lamprey_swim.toml")))}
    assert own["body.kind"]["value"] == '"lamprey"'


def test_unknown_key_in_a_file_names_key_file_and_line(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('description = "x"\n[drive]\nglobal = 0.4\nglobl = 0.5\n')
    with pytest.raises(animat.SceneError) as e:
        animat.Scene.load(f)
    assert e.value.key == "drive.globl"
    assert e.value.file == str(f)
    assert e.value.line == 4
    assert "drive.globl" in str(e.value) and "unknown key" in str(e.value)


def test_value_out_of_range_in_a_file(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('[simulation]\n\ndt_s = -1.0\n')
    with pytest.raises(animat.SceneError) as e:
        animat.Scene.load(f)
    assert (e.value.key, e.value.file, e.value.line) == ("simulation.dt_s", str(f), 3)


def test_bad_override_names_the_key():
    with pytest.raises(animat.SceneError) as e:
        animat.Scene.load(scene_path("lamprey_swim.toml"), set={"drive.global": 50})
    assert e.value.key == "drive.global"
    assert e.value.file == "--set"
    assert e.value.line is None
    with pytest.raises(animat.SceneError) as e:
        animat.Scene().with_({"drive.nonsense": 1})
    assert e.value.key == "drive.nonsense"


def test_syntax_error_and_missing_file(tmp_path):
    f = tmp_path / "broken.toml"
    f.write_text('[drive]\nglobal = = 1\n')
    with pytest.raises(animat.SceneError) as e:
        animat.Scene.load(f)
    assert e.value.file == str(f) and e.value.line == 2 and e.value.key is None
    missing = tmp_path / "nowhere.toml"
    with pytest.raises(animat.SceneError) as e:
        animat.Scene.load(missing)
    assert e.value.file == str(missing) and "no such scene file" in str(e.value)


def test_scene_error_is_a_value_error_and_bad_values_are_type_errors():
    assert issubclass(animat.SceneError, ValueError)
    with pytest.raises(TypeError):
        animat.Scene().with_({"drive.global": object()})
