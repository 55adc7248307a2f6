"""Scenarios from a file, a preset, TOML text and a dict are the same
scenario (same resolved tree and hash, same results bit for bit);
overrides act as `--set`; a scenario survives pickle (how it travels to
Dask workers)."""

import pickle
import tomllib

import numpy as np

import trackdyn
from conftest import REPO

FILE = REPO / "examples" / "quarter_car_harmonic.toml"
SHORT = ["simulation.t_end_s=0.5"]


def test_file_text_dict_and_preset_are_one_scenario():
    text = FILE.read_text()
    a = trackdyn.Scenario.from_file(str(FILE), SHORT)
    b = trackdyn.Scenario.from_toml(text, SHORT)
    c = trackdyn.Scenario.from_dict(tomllib.loads(text), SHORT)
    d = trackdyn.preset("quarter-car", SHORT)
    assert a.sha256 == b.sha256 == c.sha256 == d.sha256
    runs = [trackdyn.run(s) for s in (a, b, c, d)]
    for r in runs[1:]:
        np.testing.assert_array_equal(r.values, runs[0].values)
        np.testing.assert_array_equal(r.time, runs[0].time)


def test_load_accepts_every_form():
    text = FILE.read_text()
    ref = trackdyn.load(FILE, SHORT).sha256
    assert trackdyn.load(str(FILE), SHORT).sha256 == ref
    assert trackdyn.load("quarter-car", SHORT).sha256 == ref
    assert trackdyn.load(tomllib.loads(text), SHORT).sha256 == ref
    assert trackdyn.load(trackdyn.preset("quarter-car"), SHORT).sha256 == ref


def test_overrides_set_values():
    sc = trackdyn.preset("quarter-car", ["bodies.body.mass_kg=500"])
    assert float(trackdyn._core.Scenario.get_json(sc, "bodies.body.mass_kg")) == 500.0
    again = trackdyn.preset("quarter-car").with_overrides(["bodies.body.mass_kg=500"])
    assert again.sha256 == sc.sha256
    assert trackdyn.preset("quarter-car").sha256 != sc.sha256


def test_pickle_keeps_the_scenario():
    sc = trackdyn.preset("aircraft-model2", SHORT)
    back = pickle.loads(pickle.dumps(sc))
    assert back.sha256 == sc.sha256
    assert back.file == sc.file
    assert back.to_toml() == sc.to_toml()


def test_presets_listed():
    names = [n for n, _ in trackdyn.presets()]
    assert "quarter-car" in names and "aircraft-takeoff-1.8" in names
