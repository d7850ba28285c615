"""Scenes: loading, validation messages and round trips through dicts and JSON."""

import json

import numpy as np
import pytest

import clshade
from support import random_scene


@pytest.mark.parametrize("name", ["default.json", "many-lights.json"])
def test_scene_files_round_trip(repo, name):
    scene = clshade.Scene.load(repo / "scenes" / name)
    d = scene.to_dict()
    again = clshade.Scene.from_dict(d)
    assert again.to_dict() == d
    assert again == scene
    # The file's own values survive (the dict adds defaults, it loses nothing).
    original = json.loads((repo / "scenes" / name).read_text())
    assert len(d["lights"]) == len(original["lights"]) == scene.light_count
    assert len(d["materials"]) == len(original["materials"]) == scene.material_count
    assert d["eye"] == pytest.approx(original["eye"])
    for got, want in zip(d["lights"], original["lights"]):
        for key, value in want.items():
            assert got[key] == (pytest.approx(value) if not isinstance(value, str) else value)


def test_every_key_round_trips():
    d = random_scene(1, specular_model="blinn", lights=(2, 2, 2), clamp=True)
    d["lights"][0]["range"] = 3.5
    d["lights"][2]["cutoff"] = 180
    scene = clshade.Scene.from_dict(d)
    back = scene.to_dict()
    assert clshade.Scene.from_dict(back).to_dict() == back
    assert back["specular_model"] == "blinn" and back["clamp"] is True
    assert back["lights"][0]["range"] == pytest.approx(3.5)
    assert "range" not in back["lights"][1]  # no range: the key is left out
    # Values are float32 in the library: equal to the dict's within float32 rounding.
    for got, want in zip(back["materials"], d["materials"]):
        assert got["shininess"] == pytest.approx(want["shininess"], rel=2**-23)
        assert got["diffuse"] == pytest.approx(want["diffuse"], rel=2**-23)


def test_from_json_and_to_json_agree(repo):
    text = (repo / "scenes" / "default.json").read_text()
    scene = clshade.Scene.from_json(text)
    assert clshade.Scene.from_json(scene.to_json()) == scene
    assert clshade.Scene.from_json(text.encode()) == scene


def test_numpy_values_in_dicts():
    d = random_scene(2)
    d["eye"] = np.array(d["eye"], np.float32)
    d["materials"][0]["shininess"] = np.float64(7)
    scene = clshade.Scene.from_dict(d)
    assert scene.to_dict()["materials"][0]["shininess"] == 7


def test_embedded_scenes(repo):
    assert "default" in clshade.Scene.embedded_names()
    assert clshade.Scene.embedded("default") == clshade.Scene.load(repo / "scenes/default.json")
    with pytest.raises(clshade.InputError, match="nosuch"):
        clshade.Scene.embedded("nosuch")


@pytest.mark.parametrize("change,match", [
    (lambda d: d["lights"][0].update(cutoff=30), r"lights\[0\].*cutoff"),
    (lambda d: d["materials"][1].update(shininess=-1), r"materials\[1\]\.shininess"),
    (lambda d: d.update(eye=[0, 1]), "eye"),
    (lambda d: d.update(colour=[1, 1, 1]), "colour"),
    (lambda d: d.pop("materials"), "materials"),
    (lambda d: d["lights"][0].update(range=0), "range"),
])
def test_invalid_dicts_name_the_json_path(change, match):
    d = random_scene(3)
    change(d)
    with pytest.raises(clshade.InputError, match=match) as info:
        clshade.Scene.from_dict(d)
    assert str(info.value).startswith("<dict>")


def test_non_json_values_are_input_errors():
    d = random_scene(4)
    d["eye"] = [0.0, float("nan"), 1.0]
    with pytest.raises(clshade.InputError, match="NaN and infinities"):
        clshade.Scene.from_dict(d)
    d["eye"] = [0, object(), 1]
    with pytest.raises(clshade.InputError, match="not a JSON value"):
        clshade.Scene.from_dict(d)
    with pytest.raises(TypeError, match="expected a dict"):
        clshade.Scene.from_dict([1, 2])


def test_malformed_json_and_files(tmp_path):
    with pytest.raises(clshade.InputError, match="mine.json:1:19: malformed JSON"):
        clshade.Scene.from_json('{"eye": [0, 0, 0],', source_name="mine.json")
    with pytest.raises(clshade.InputError, match="missing.json"):
        clshade.Scene.load(tmp_path / "missing.json")
    # A path that never ends is bad input at the size limit, not a MemoryError.
    with pytest.raises(clshade.InputError, match="/dev/zero: larger than 256 MiB"):
        clshade.Scene.load("/dev/zero")
    with pytest.raises(TypeError):
        clshade.Scene.load(42)
    with pytest.raises(TypeError, match="Scene.load"):
        clshade.Scene()


def test_repr_and_equality():
    a = clshade.Scene.from_dict(random_scene(5, specular_model="blinn"))
    assert repr(a) == "<clshade.Scene: 3 materials, 5 lights, blinn>"
    assert a != clshade.Scene.from_dict(random_scene(6))
    assert a == clshade.Scene.from_dict(a.to_dict())
