"""e_m cross-validation, r_ROA from meshed iso-surfaces, automatic kernel width."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.multi import (
    ClassifierModulatedDS,
    MultiAttractorDS,
    choose_kernel_width,
    cross_validate,
    region_of_attraction,
    velocity_error_pct,
)
from graspds.multi.roa import iso_points
from graspds.multi.velocity_error import fold_splits

ROA = dict(n_levels=4, resolution=40, max_points=12, dt=0.02, max_steps=1200, tol=2e-2)
BOX = ([-3.0, -3.0], [3.0, 3.0])


def test_fold_splits_partition_the_demos():
    splits = fold_splits(10, 5, 2, np.random.default_rng(0))
    assert len(splits) == 5
    for train, test in splits:
        assert len(train) == 4 and len(test) == 6
        assert sorted(np.concatenate([train, test])) == list(range(10))


def test_cross_validated_error_is_small(four_spirals, asvm):
    sets, bases = four_spirals
    cv = cross_validate(MultiAttractorDS(gamma=asvm.gamma, base_ds=bases), sets, n_folds=4, train_folds=2,
                        random_state=0)
    assert cv.test.shape == (4, 4) and cv.train.shape == (4, 4)
    assert np.all(cv.test_mean < 1.0)
    assert np.all(velocity_error_pct(asvm, sets) <= cv.test_mean.max() + 1.0)
    with pytest.raises(ParameterError, match="train_folds"):
        cross_validate(asvm, sets, n_folds=4, train_folds=4)


def test_iso_points_of_a_circle():
    g = np.linspace(-1, 1, 81)
    X, Y = np.meshgrid(g, g, indexing="ij")
    pts = iso_points(-(X**2 + Y**2), -0.25, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    assert np.allclose(np.linalg.norm(pts, axis=1), 0.5, atol=2e-3)


def test_roa_full_for_asvm_and_spurious_for_classifier_modulation(four_spirals, asvm):
    sets, bases = four_spirals
    full = region_of_attraction(asvm, 0, *BOX, **ROA)
    assert full.r_roa == 1.0 and full.n_points.sum() > 0
    clf = ClassifierModulatedDS(gamma=asvm.gamma, base_ds=bases).fit(sets)
    res = [region_of_attraction(clf, m, *BOX, **ROA) for m in range(4)]
    assert min(r.r_roa for r in res) < 1.0                  # ends at classifier maxima (Fig. 3.3)
    assert sum(r.n_spurious for r in res) > 0


def test_kernel_width_choice_prefers_large_roa_within_error(four_spirals):
    sets, bases = four_spirals
    choice = choose_kernel_width(MultiAttractorDS(base_ds=bases), sets, [1.0, 6.0], *BOX, max_error_pct=1.0,
                                 n_folds=4, train_folds=3, roa_options=ROA, random_state=0)
    assert choice.gammas.tolist() == [1.0, 6.0]
    ok = choice.cv_error_worst_class <= 1.0
    assert choice.feasible == ok.any()
    if ok.any():
        assert choice.r_roa_mean[list(choice.gammas).index(choice.gamma)] == choice.r_roa_mean[ok].max()
