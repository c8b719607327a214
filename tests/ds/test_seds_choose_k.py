import numpy as np
import pytest

from graspds.data import DemoSet
from graspds.ds import SEDS
from graspds.ds.seds_choose_k import check_candidates, fit_seds_choosing_k
from graspds.ds.reproduction import reproduction_error
from graspds.errors import ParameterError

OPTIONS = dict(max_iter=30, n_init=1, random_state=0)


def _curved_demos():
    """Three 2-D demos along curved paths into the origin (a single linear system
    cannot follow them)."""
    t = np.linspace(0.0, 1.0, 120)
    out = []
    for a in (1.0, 1.2, 0.8):
        s = (1.0 - t) ** 2
        x = np.c_[a * np.sin(np.pi * s), s * (1.0 + 0.5 * np.cos(3.0 * s))] * s[:, None]
        out.append((t * 2.0, x - x[-1]))
    return DemoSet.from_arrays(out, attractor=[0.0, 0.0], end_atol=1e-6)


@pytest.mark.parametrize("value", [None, 3, (2, 4), [1, 2, 3]])
def test_candidates_accepted(value):
    check_candidates("X", "n_components", value)


@pytest.mark.parametrize("value", [0, 1.5, True, (), (2, 2), (2, 0), "3", (2, None)])
def test_bad_candidates_are_refused_by_name(value):
    with pytest.raises(ParameterError, match="n_components_hand"):
        check_candidates("CDS", "n_components_hand", value)


def test_a_single_k_is_a_plain_seds_fit():
    demos = _curved_demos()
    chosen = fit_seds_choosing_k(2, demos, **OPTIONS)
    plain = SEDS(2, **OPTIONS).fit(demos)
    assert chosen.n_components_ == 2
    np.testing.assert_array_equal(chosen.means_, plain.means_)


def test_the_candidate_with_the_lowest_reproduction_error_is_kept():
    demos = _curved_demos()
    errors = {k: reproduction_error(SEDS(k, **OPTIONS).fit(demos), demos) for k in (1, 2, 4)}
    chosen = fit_seds_choosing_k((1, 2, 4), demos, **OPTIONS)
    assert chosen.n_components_ == min(errors, key=errors.get)
    assert reproduction_error(chosen, demos) == pytest.approx(min(errors.values()))
    assert min(errors, key=errors.get) != 1  # not simply the first candidate
