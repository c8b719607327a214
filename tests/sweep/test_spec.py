"""Sweep files: parsing, cell expansion (grid, random, seeds), keys, malformed files."""

import pytest

from graspds.errors import ParameterError
from graspds.sweep import expand_cells, load_sweep, parse_sweep

GRID_AND_RANDOM = """
    [sweep]
    name = "mixed"
    cell = "trivial"
    metrics = ["value"]

    [fixed]
    n = 4

    [grid]
    x = [1, 2, 3]
    busy_ms = [0, 0.5]

    [random]
    samples = 4
    seed = 7
    [random.params]
    sleep_s = {uniform = [0.0, 0.001]}

    [seeds]
    count = 2
    start = 10
"""


def test_grid_random_and_seeds_expand_to_their_product(write_sweep):
    spec = load_sweep(write_sweep(GRID_AND_RANDOM))
    cells = expand_cells(spec)
    assert len(cells) == 3 * 2 * 4 * 2
    assert len({c.key for c in cells}) == len(cells)
    assert {c.params["seed"] for c in cells} == {10, 11}
    assert all(c.params["n"] == 4 for c in cells)
    draws = {c.params["sleep_s"] for c in cells}
    assert len(draws) == 4 and all(0.0 <= d < 0.001 for d in draws)
    assert spec.parameter_names == ["n", "x", "busy_ms", "sleep_s", "seed"]


def test_keys_are_stable_and_name_the_parameters(write_sweep):
    path = write_sweep(GRID_AND_RANDOM)
    first, again = expand_cells(load_sweep(path)), expand_cells(load_sweep(path))
    assert [c.key for c in first] == [c.key for c in again]
    other = write_sweep(GRID_AND_RANDOM.replace("seed = 7", "seed = 8"), "other.toml")
    assert {c.key for c in expand_cells(load_sweep(other))}.isdisjoint({c.key for c in first})


def test_random_distributions_stay_in_their_bounds():
    spec = parse_sweep({"sweep": {"name": "r", "cell": "trivial"},
                        "random": {"samples": 50, "params": {"x": {"log_uniform": [0.1, 100.0]},
                                                             "n": {"int": [2, 5]},
                                                             "fail": {"choice": ["", "no"]}}}})
    cells = expand_cells(spec)
    assert all(0.1 <= c.params["x"] < 100.0 for c in cells)
    assert {c.params["n"] for c in cells} == {2, 3, 4, 5}
    assert {c.params["fail"] for c in cells} == {"", "no"}
    assert "seed" not in cells[0].params


MALFORMED = [
    ('[sweep]\nname = "a"\ncell = "nope"\n[grid]\nx = [1]\n', "[sweep] cell"),
    ('[sweep]\nname = "a"\ncell = "trivial"\n[grid]\nx = 3\n', "[grid] x"),
    ('[sweep]\nname = "a"\ncell = "trivial"\n[grid]\nx = []\n', "[grid] x"),
    ('[sweep]\nname = "a"\ncell = "trivial"\ncolour = "red"\n[grid]\nx = [1]\n', "[sweep] colour"),
    ('[sweep]\ncell = "trivial"\n[grid]\nx = [1]\n', "[sweep] name"),
    ('[sweep]\nname = "a"\ncell = "trivial"\n[grid]\nwidth = [1]\n', "parameter width"),
    ('[sweep]\nname = "a"\ncell = "trivial"\ntimeout_s = -1\n[grid]\nx = [1]\n', "[sweep] timeout_s"),
    ('[sweep]\nname = "a"\ncell = "trivial"\n[random]\nsamples = 2\n[random.params]\nx = {normal = [0, 1]}\n',
     "[random.params] x"),
    ('[sweep]\nname = "a"\ncell = "trivial"\n[random]\nsamples = 2\n[random.params]\nx = {uniform = [2, 1]}\n',
     "[random.params] x"),
    ('[sweep]\nname = "a"\ncell = "trivial"\n[grid]\nx = [1]\n[seeds]\nvalues = [1, 1]\n', "[seeds] values"),
    ('[sweep]\nname = "a"\ncell = "trivial"\nmetrics = ["speed"]\n[grid]\nx = [1]\n', "[sweep] metrics"),
    ('[sweep]\nname = "a"\ncell = "estimator"\nestimator = "seds"\ndata = "lasa"\n[grid]\nshape = ["Angle"]\n',
     "[seeds]"),
    ('[sweep]\nname = "a"\ncell = "estimator"\nestimator = "seds"\ndata = "lasa"\n[grid]\nshape = ["Nope"]\n'
     '[seeds]\ncount = 1\n', "parameter shape"),
    ('[sweep]\nname = "a"\ncell = "estimator"\nestimator = "seds"\ndata = "lasa"\n[grid]\nshape = ["Angle"]\n'
     'K = [2]\n[seeds]\ncount = 1\n', "parameter K"),
    ('[sweep]\nname = "a"\ncell = "bench"\nsuite = "lasa"\n[grid]\nquick = [true]\n[seeds]\ncount = 1\n',
     "[seeds]"),
    ('[sweep]\nname = "a"\ncell = "bench"\nsuite = "gsvm"\n[grid]\nfast = [true]\n', "parameter fast"),
    ('[sweep]\nname = "a"\ncell = "trivial"\n[grid]\nx = [1]\nseed = [1]\n', "parameter seed"),
    ('[sweep]\nname = "a"\ncell = "trivial"\n[grid]\nx = [1, 2\n', "not valid TOML"),
]


@pytest.mark.parametrize("text,key", MALFORMED)
def test_a_malformed_file_names_the_key_in_one_line(text, key, write_sweep):
    with pytest.raises(ParameterError) as info:
        load_sweep(write_sweep(text))
    message = str(info.value)
    assert key in message
    assert "sweep.toml: " in message
    assert "\n" not in message


def test_bench_cells_accept_the_suites_options():
    spec = parse_sweep({"sweep": {"name": "g", "cell": "bench", "suite": "gsvm", "metrics": ["wall_s"]},
                        "fixed": {"quick": True}, "seeds": {"values": [0, 1]}})
    assert [c.params for c in expand_cells(spec)] == [{"quick": True, "seed": 0}, {"quick": True, "seed": 1}]


def test_two_sweeps_never_share_a_key(write_sweep):
    first = expand_cells(load_sweep(write_sweep(GRID_AND_RANDOM)))
    renamed = expand_cells(load_sweep(write_sweep(GRID_AND_RANDOM.replace('"mixed"', '"other"'), "renamed.toml")))
    assert [c.params for c in renamed] == [c.params for c in first]
    assert {c.key for c in renamed}.isdisjoint({c.key for c in first})
