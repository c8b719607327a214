"""Tests for the perturbation events of graspds.sim.perturbations that act on a fake
episode context (the events run in real episodes are tested in test_episode.py)."""

from types import SimpleNamespace

import numpy as np
import pytest

import graspds.sim.perturbations as perturbations
from graspds.sim.perturbations import SlowFall


class FakeScene:
    def __init__(self):
        self.handles = {"ball2": SimpleNamespace(body=3)}
        self.data = SimpleNamespace(xfrc_applied=np.zeros((5, 6)))
        self.model = SimpleNamespace(body_subtreemass=np.full(5, 0.1))


class FakeContext:
    def __init__(self):
        self.scene, self.watches = FakeScene(), []

    def watch(self, check):
        self.watches.append(check)


def test_slow_fall_until_touch_restores_the_full_weight_at_the_first_touch(monkeypatch):
    ctx = FakeContext()
    touching = []
    monkeypatch.setattr(perturbations, "fingers_touching", lambda scene, name: tuple(touching))
    assert "until it touches" in SlowFall(1.0, "ball2", 0.9, until_touch=True).apply(ctx)
    force = ctx.scene.data.xfrc_applied
    assert force[3, 2] == pytest.approx(0.9 * 0.1 * 9.81) and len(ctx.watches) == 1
    check = ctx.watches[0]
    assert check(ctx) is None and force[3, 2] > 0.0  # not touched yet: still slowed
    touching.append("palm")
    assert "full weight" in check(ctx) and force[3, 2] == 0.0
    SlowFall(1.0, "ball2", 0.9).apply(ctx)
    assert len(ctx.watches) == 1  # without until_touch nothing is watched
