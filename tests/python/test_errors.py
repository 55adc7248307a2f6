"""Errors are Python exceptions of one hierarchy carrying the key path."""

import pytest

import trackdyn
from trackdyn import errors


def test_bad_value_names_its_key_path():
    with pytest.raises(trackdyn.ScenarioError) as e:
        trackdyn.run(trackdyn.preset("quarter-car", ["bodies.body.mass_kg=-400"]))
    assert e.value.key_path == "bodies.body.mass_kg"
    assert "bodies.body.mass_kg" in str(e.value)
    assert isinstance(e.value, trackdyn.TrackdynError)
    assert e.value.file == "<built-in quarter-car>"


def test_unknown_key_in_a_dict():
    d = {"motion": {"kind": "polynomial", "coefficients": [0.0, 10.0]}, "bodyz": []}
    with pytest.raises(trackdyn.ScenarioError) as e:
        trackdyn.Scenario.from_dict(d)
    assert "bodyz" in str(e.value)


def test_override_of_a_missing_key():
    with pytest.raises(trackdyn.ScenarioError) as e:
        trackdyn.preset("quarter-car", ["bodies.nobody.mass_kg=1"])
    assert e.value.key_path == "bodies.nobody.mass_kg"


def test_toml_syntax_error():
    with pytest.raises(trackdyn.ScenarioError) as e:
        trackdyn.Scenario.from_toml("[motion\nkind = 1", file="broken.toml")
    assert e.value.file == "broken.toml"


def test_missing_file_is_an_io_error():
    with pytest.raises(trackdyn.TrackdynIOError) as e:
        trackdyn.Scenario.from_file("/nonexistent/scenario.toml")
    assert isinstance(e.value, OSError)
    assert e.value.file == "/nonexistent/scenario.toml"


def test_option_out_of_range():
    with pytest.raises(trackdyn.OptionError, match="--points"):
        trackdyn.frf("quarter-car", points=1)
    with pytest.raises(trackdyn.OptionError, match="no channel|no wheel"):
        trackdyn.frf("quarter-car", wheel="nowhere")


def test_numerical_error():
    # a free body without support has no static equilibrium
    d = {
        "motion": {"kind": "polynomial", "coefficients": [0.0, 10.0]},
        "bodies": [{"name": "b", "mass_kg": 1.0, "coordinates": ["z"]}],
    }
    with pytest.raises(trackdyn.NumericalError) as e:
        trackdyn.run(d)
    assert "equilibrium" in str(e.value)


def test_callback_exception_stops_the_analysis():
    class Stop(Exception):
        pass

    calls = []

    def cb(phase, done, total):
        calls.append((phase, done, total))
        raise Stop()

    with pytest.raises(Stop):
        trackdyn.run("quarter-car", progress=cb)
    assert calls and calls[0][0] == "simulating"


def test_errors_pickle_with_their_attributes():
    import pickle

    e = errors.ScenarioError("m", "f.toml", "a.b")
    back = pickle.loads(pickle.dumps(e))
    assert (back.message, back.file, back.key_path) == ("m", "f.toml", "a.b")
