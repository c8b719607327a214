"""The LASA bench: protocol split, report shape, and plots on one shape."""

import json

import numpy as np
import pytest

from graspds.bench import lasa
from graspds.data import load_lasa
from graspds.errors import ParameterError


def test_dsopt_split_uses_demos_1_to_4_subsampled_and_5_to_7():
    demos = load_lasa("Angle")
    train, test = lasa.split_dsopt(demos)
    assert len(train) == 4 and len(test) == 3
    np.testing.assert_array_equal(train[0].x, demos[0].x[::2])
    np.testing.assert_array_equal(test[0].x, demos[4].x)


def test_report_on_one_shape(tmp_path):
    report = lasa.run(tmp_path / "lasa.json", tmp_path / "plots", methods=["gmr", "seds"],
                      shapes=["Angle"], show_progress=False)
    on_disk = json.loads((tmp_path / "lasa.json").read_text())
    assert on_disk["suite"] == "lasa" and on_disk["rows"] == report["rows"]
    assert {r["method"] for r in report["rows"]} == {"gmr", "seds"}
    for method in ("gmr", "seds"):
        s = report["summary"][method]
        for key in ("vrmse_test_mean", "edot_test_mean", "dtwd_test_mean", "sea_test_mean",
                    "train_s_median", "query_us_p50", "batch_states_per_s"):
            assert np.isfinite(s[key]) and s[key] >= 0, key
        assert (tmp_path / "plots" / f"Angle_{method}.png").stat().st_size > 10_000
    # SEDS is stable by construction: every test rollout reaches the attractor.
    assert report["summary"]["seds"]["converged_test_mean"] == 1.0


def test_bad_arguments():
    with pytest.raises(ParameterError, match="protocol"):
        lasa.run("x.json", protocol="mine")
    with pytest.raises(ParameterError, match="repeats"):
        lasa.run("x.json", repeats=0)
