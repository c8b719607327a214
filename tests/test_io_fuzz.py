"""Fuzz test of graspds.load: a saved model of every registered class, damaged at
random (header entries, types, nesting, array shapes, dtypes, values, byte flips,
truncation, member renames), either loads as a model with valid parameters or is
refused with ModelFileError; never another exception, never more than a bounded
amount of memory."""

import functools
import json
from datetime import timedelta

import numpy as np
import pytest
from file_mutations import (
    FUZZ_EXAMPLES,
    forged_npy,
    load_refusing,
    mutated_archive,
    npy_bytes,
    npy_parts,
    read_members,
    zip_bytes,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspds
from graspds.base import Model
from graspds.constraints import ConstraintAwareDS
from graspds.coupled import CDS, CouplingFromHandSpeed, ImplicitCouplingDS
from graspds.data import Demo, DemoSet, ReachGraspDemoSet
from graspds.data.synthetic_tool_use import synthetic_tool_use
from graspds.energy import DemonstrationCostMap, EnergyMap
from graspds.ds import GMRDS, LPVDS, SEDS, DynamicalSystem, LinearDS, MeanTrajectoryDS
from graspds.errors import GraspdsError, ModelFileError
from graspds.io import MODEL_REGISTRY, _import_model_packages
from graspds.mixtures import AnchoredGaussianMixture, GaussianMixture
from graspds.model_header import HEADER_KEY
from graspds.multi import ClassifierModulatedDS, MultiAttractorDS, SVMSwitchingDS
from graspds.svm import GradientSVM
from graspds.svm.constraints import GradientInequality, ValueInequality

SMALL_SEDS = dict(n_init=1, max_iter=30)
CLASSES = ["LinearDS", "GaussianMixture", "AnchoredGaussianMixture", "GMRDS", "SEDS", "CouplingFromHandSpeed",
           "CDS", "ImplicitCouplingDS", "GradientSVM", "EnergyMap",
           "DemonstrationCostMap", "LPVDS", "MeanTrajectoryDS", "MultiAttractorDS", "SVMSwitchingDS",
           "ClassifierModulatedDS", "ConstraintAwareDS"]


def _spiral(n=60):
    t = np.linspace(0.0, 2.0, n)
    X = np.column_stack([np.exp(-t) * np.cos(2 * t), np.exp(-t) * np.sin(2 * t)])
    return X, np.gradient(X, t, axis=0)


def _reach_grasp():
    demos = []
    rng = np.random.default_rng(0)
    posture = np.array([0.8, 0.7])
    for _ in range(3):
        t = np.linspace(0.0, 1.5, 40)
        s = np.clip(t / 1.2, 0, 1)
        x0 = rng.uniform(0.2, 0.3, size=3)
        x = x0 * (1 - (10 * s**3 - 15 * s**4 + 6 * s**5))[:, None]
        d = np.linalg.norm(x, axis=1)
        channels = {"fingers": posture - 0.5 * (d / d[0])[:, None] * [1.0, 0.8],
                    "orientation": np.outer(d / d[0], [0.3, -0.2, 0.1])}
        demos.append(Demo(t, x, np.gradient(x, t, axis=0), channels))
    return ReachGraspDemoSet(DemoSet(tuple(demos), np.zeros(3)), grasp_posture=posture)


def _svm():
    rng = np.random.default_rng(0)
    P = rng.normal(size=(12, 2))
    y = np.where(P[:, 0] > 0, 1.0, -1.0)
    G = rng.normal(size=(3, 2))
    return GradientSVM(gamma=0.5).fit([ValueInequality(P, y, C=1.0), GradientInequality(G, G, C=1.0)])


def _two_classes():
    """Two small motion classes with linear base systems (attractors at -1 and +1)."""
    sets, bases = [], []
    for sign in (-1.0, 1.0):
        target = np.array([sign, 0.0])
        t = np.linspace(0.0, 2.0, 12)
        demos = [(t, target + np.outer(np.exp(-2 * t), [sign * 0.8, off])) for off in (-0.5, 0.5)]
        sets.append(DemoSet.from_arrays(demos, attractor=target))
        bases.append(LinearDS(A=-2.0 * np.eye(2), x_star=target))
    return sets, bases


@functools.lru_cache(maxsize=1)
def _models():
    X, V = _spiral()
    u = np.linspace(0.0, 1.0, 50)
    UY = np.column_stack([u, 2 * u + 0.01 * np.sin(9 * u)])
    rg = _reach_grasp()
    return {
        "LinearDS": LinearDS(A=[[-1.0, 0.5], [-0.5, -1.0]], x_star=[0.1, 0.2]),
        "GaussianMixture": GaussianMixture(2, random_state=0).fit(np.hstack([X, V])),
        "AnchoredGaussianMixture": AnchoredGaussianMixture(2, n_inputs=1, random_state=0).fit(UY),
        "GMRDS": GMRDS(2, random_state=0).fit(X, V),
        "SEDS": SEDS(2, random_state=0, **SMALL_SEDS).fit(X, V),
        "CouplingFromHandSpeed": CouplingFromHandSpeed().fit([0.1, 0.2, 0.3], [1.0, 1.2, 1.5], [2.0, 1.8, 1.1]),
        "CDS": CDS(2, 2, 2, n_components_orientation=2, seds_options=SMALL_SEDS, random_state=0).fit(rg),
        "ImplicitCouplingDS": ImplicitCouplingDS(2, seds_options=SMALL_SEDS, random_state=0).fit(rg),
        "GradientSVM": _svm(),
        "EnergyMap": EnergyMap(gamma=2.0, C=10.0).fit(DemoSet.from_arrays([(np.linspace(0, 1, 15), X[::4])],
                                                                          attractor=X[-1], end_atol=1.0)),
        "DemonstrationCostMap": DemonstrationCostMap().fit(DemoSet.from_arrays([(np.linspace(0, 1, 60), X)],
                                                                               attractor=X[-1], end_atol=1.0)),
        "LPVDS": LPVDS(2, random_state=0).fit(X - X[-1], V),
        **{cls.__name__: cls(gamma=1.0, base_ds=_two_classes()[1]).fit(_two_classes()[0])
           for cls in (MultiAttractorDS, SVMSwitchingDS, ClassifierModulatedDS)},
        "ConstraintAwareDS": ConstraintAwareDS(d_thrd=0.02, c_act=1.5, max_gp_points=40).fit(
            synthetic_tool_use(np.random.default_rng(0), 3, 1, n_approach=30, n_transit=30, n_path=40)),
        "MeanTrajectoryDS": MeanTrajectoryDS(n_phases=20).fit(DemoSet.from_arrays([(np.linspace(0, 2, 60), X)],
                                                                                 attractor=X[-1])),
    }


class _Saved(dict):
    def __repr__(self) -> str:
        return "<saved models>"


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """name -> (members of the saved file, its header dict)."""
    folder = tmp_path_factory.mktemp("models")
    out = _Saved()
    for name, model in _models().items():
        path = graspds.save(model, folder / f"{name}.npz")
        graspds.load(path)  # warm the compiled paths before timing anything
        members = read_members(path)
        header = json.loads(npy_parts(dict(members)[HEADER_KEY + ".npy"])[1])
        out[name] = (members, header)
    return out


def test_every_registered_class_is_fuzzed():
    _import_model_packages()
    assert set(MODEL_REGISTRY) == set(_models()) == set(CLASSES)


def test_every_registered_class_constrains_every_parameter_and_state_entry():
    _import_model_packages()
    import inspect

    for name, model in _models().items():
        cls = type(model)
        params = set(inspect.signature(cls.__init__).parameters) - {"self"}
        assert set(cls._parameter_constraints) == params, name
        assert cls._state_spec is not None and set(cls._state_spec) == set(model._get_state()), name


def _load_checked(path):
    """Load under the memory bound; the model or None (refused); anything else propagates.
    A loaded model has valid parameters and answers a query."""
    model = load_refusing(graspds.load, path, ModelFileError)
    if model is not None:
        assert isinstance(model, Model)
        type(model).validate_parameters(model.get_params(deep=False))
        try:
            if isinstance(model, DynamicalSystem):
                model.velocity(np.zeros(model.dim))
            elif isinstance(model, GaussianMixture):
                model.score_samples(np.zeros((1, model.means_.shape[1])))
            elif isinstance(model, GradientSVM):
                model.value_and_gradient(np.zeros(model.n_features_in_))
            elif isinstance(model, CouplingFromHandSpeed):
                model.predict(0.2)
            elif isinstance(model, ConstraintAwareDS):
                model.step_pose(np.zeros(3), np.eye(3), np.zeros(3), np.eye(3))
                model.critical_region(np.zeros(3), np.eye(3))
        except GraspdsError:
            pass
    return model


@pytest.mark.parametrize("name", CLASSES)
@settings(max_examples=FUZZ_EXAMPLES, deadline=timedelta(seconds=10),
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                 HealthCheck.data_too_large])
@given(data=st.data())
def test_damaged_model_files_only_raise_model_file_error(name, saved, tmp_path, data):
    members, header = saved[name]
    blob = data.draw(mutated_archive(members, HEADER_KEY + ".npy", header))
    path = tmp_path / "damaged.npz"
    path.write_bytes(blob)
    _load_checked(path)


def test_declared_enormous_shape_is_refused_without_allocating(saved, tmp_path):
    members, _ = saved["GaussianMixture"]
    name, member = next((n, m) for n, m in members if "means_" in n)
    meta, data = npy_parts(member)
    forged = forged_npy("<f8", False, (2**40, 4), data)
    path = tmp_path / "huge.npz"
    path.write_bytes(zip_bytes([(n, forged if n == name else m) for n, m in members]))
    with pytest.raises(ModelFileError, match="declares float64"):
        graspds.load(path)


def test_deeply_nested_header_is_refused(saved, tmp_path):
    members, header = saved["LinearDS"]
    text = json.dumps(header).replace('"stable": true', '"stable": ' + "[" * 100_000 + "]" * 100_000)
    path = tmp_path / "deep.npz"
    path.write_bytes(zip_bytes([(n, npy_bytes(np.frombuffer(text.encode(), np.uint8)) if n.startswith(HEADER_KEY)
                                 else m) for n, m in members]))
    with pytest.raises(ModelFileError, match="nests 100003 levels deep"):
        graspds.load(path)


def test_parameter_of_the_wrong_type_is_refused(saved, tmp_path):
    members, header = saved["GMRDS"]
    header = json.loads(json.dumps(header))
    header["model"]["params"]["max_iter"] = {"__dict__": {"a": 1}}
    text = json.dumps(header).encode()
    path = tmp_path / "param.npz"
    path.write_bytes(zip_bytes([(n, npy_bytes(np.frombuffer(text, np.uint8)) if n.startswith(HEADER_KEY) else m)
                                for n, m in members]))
    with pytest.raises(ModelFileError, match="max_iter must be an integer >= 1"):
        graspds.load(path)
