"""The thesis' qualitative claims on the minimal 1-D-hand / 1-finger example
(Sec. 2.4.3, Figs. 2.4-2.8): pushing the hand away makes the CDS fingers reopen,
more with a larger beta and faster with a larger alpha; the implicitly coupled
single mixture does not reopen and closes ahead of the demonstrations."""

import numpy as np
import pytest

from graspds.coupled import ImplicitCouplingDS

DT, T_P, PUSH, WINDOW = 0.01, 0.9, 0.15, 1.0
K_P = int(round(T_P / DT))


def _push(t, s):
    if abs(t - T_P) < 1e-9:
        return s + np.array([PUSH, 0.0])
    return None


@pytest.fixture(scope="module")
def start(cds1d, demos1d):
    demo = demos1d[0]
    return np.array([demo.x[0, 0], demo.channels["fingers"][0, 0] - cds1d.grasp_posture_[0]])


def _run(cds, start, alpha=1.0, beta=1.0, push=True):
    cds.set_params(alpha=alpha, beta=beta)
    try:
        return cds.reproduce(start, dt=DT, max_steps=3000, perturb=_push if push else None)
    finally:
        cds.set_params(alpha=1.0, beta=1.0)


def _reopening(tr):
    """Amplitude (largest drop of f within WINDOW after T_p) and mean rate over 0.1 s."""
    f = tr.x[K_P:K_P + int(WINDOW / DT), 1]
    return f[0] - f.min(), (f[0] - f[10]) / (10 * DT)


def _ahead(tr, cds):
    """Mean closure ahead of the demonstrated posture after T_p: max(0, f - f~(x))."""
    x, f = tr.x[K_P:, :1], tr.x[K_P:, 1]
    return float(np.mean(np.maximum(0.0, f - cds.inferred_fingers(x)[:, 0])))


def test_the_fingers_close_without_reopening_when_unperturbed(cds1d, start):
    tr = _run(cds1d, start, push=False)
    assert tr.converged
    assert _reopening(tr)[0] < 0.005


def test_a_push_away_reopens_the_fingers_more_with_larger_beta(cds1d, start):
    amplitude = {beta: _reopening(_run(cds1d, start, beta=beta))[0] for beta in (0.3, 1.0, 3.0)}
    assert amplitude[1.0] > 0.03
    assert amplitude[0.3] < amplitude[1.0] < amplitude[3.0]


def test_a_larger_alpha_reopens_faster(cds1d, start):
    slow, fast = (_reopening(_run(cds1d, start, alpha=alpha))[1] for alpha in (1.0, 3.0))
    assert slow > 0 and fast > 1.5 * slow


def test_after_reopening_the_fingers_close_again_with_the_hand(cds1d, start):
    tr = _run(cds1d, start)
    assert tr.converged and np.linalg.norm(tr.x[-1]) < 0.01
    f = tr.x[K_P:, 1]
    lowest = int(np.argmin(f[:int(WINDOW / DT)]))
    assert np.all(np.diff(f[lowest:]) > -1e-12)
    gap = np.abs(tr.x[:, 1] - cds1d.inferred_fingers(tr.x[:, :1])[:, 0])
    assert gap[K_P + lowest:].max() < 0.1 and gap[-1] < 1e-3


def test_implicit_coupling_does_not_reopen(cds1d, demos1d, start, small_seds):
    implicit = ImplicitCouplingDS(3, orientation=False, seds_options=small_seds, random_state=0).fit(demos1d)
    single = implicit.rollout(start, dt=DT, max_steps=3000, perturb=_push)
    coupled = _run(cds1d, start)
    assert single.converged
    assert _reopening(single)[0] < 0.5 * _reopening(coupled)[0]
    assert _ahead(single, cds1d) > 2.0 * _ahead(coupled, cds1d) + 0.02
