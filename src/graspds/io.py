"""Model files: ``save(model, path)`` / ``load(path)`` for every fitted model.

Format (DESIGN.md, "Model files"): one ``.npz`` archive holding the model's arrays
plus a JSON header stored as a ``uint8`` array under the key ``__graspds_header__``::

    {"format": "graspds-model", "schema_version": 1, "created_by": "graspds 0.1.0",
     "model": {"class": "SEDS", "params": {...}, "state": {...}}}

Arrays inside ``params``/``state`` are written as ``{"__array__": "<key>"}`` references
to entries of the archive; nested models as ``{"__model__": {...}}``; lists and dicts
as ``{"__list__": [...]}`` / ``{"__dict__": {...}}``. Files are written atomically
(temporary file in the same folder, then ``os.replace``) and read with
``allow_pickle=False``; the class is looked up in :data:`MODEL_REGISTRY`, never
imported by a name found in the file.

Loading treats the file as untrusted input and refuses every malformed file with
:class:`graspds.errors.ModelFileError`, in bounded memory and time:

1. the archive and every member's ``.npy`` header are checked before any array is
   allocated (:class:`graspds.archive.NpzArchive`: declared shape and dtype against
   the member's real size, a bound on the total size);
2. the JSON header is bounded in size and nesting depth before it is parsed
   (:mod:`graspds.model_header`);
3. each model entry's hyper-parameters are validated by the class' own
   :meth:`graspds.base.Model.validate_parameters` (the same check ``fit`` runs), and
   its fitted state against the class' ``_state_spec`` (declared shapes and dtypes
   first, finiteness after reading; :mod:`graspds.fitted_state`);
4. only then is the model built, under a last guard that reports any remaining
   failure of the class' own state hooks as a ``ModelFileError``.

:func:`describe` reads what a file holds (classes, parameters, array shapes) without
building anything, for inspecting an untrusted file.
"""

from __future__ import annotations

import importlib
import inspect
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .archive import MemberInfo, NpzArchive
from .base import Model
from .errors import GraspdsError, ModelFileError
from .model_header import FORMAT_NAME, HEADER_KEY, SCHEMA_VERSION, created_by, read_header

MODEL_REGISTRY: dict[str, type[Model]] = {}

# Packages whose import registers model classes; imported (from this fixed list, never
# from a name read in a file) before a model file is decoded. Add new model packages here.
MODEL_PACKAGES = ("graspds.mixtures", "graspds.ds", "graspds.svm", "graspds.coupled", "graspds.energy",
                  "graspds.multi", "graspds.constraints")


def register_model(cls: type[Model]) -> type[Model]:
    """Class decorator: make ``cls`` loadable from model files under its class name."""
    name = cls.__name__
    if name in MODEL_REGISTRY and MODEL_REGISTRY[name] is not cls:
        raise TypeError(f"a different model class named {name!r} is already registered")
    MODEL_REGISTRY[name] = cls
    return cls


def _version() -> str:
    from . import __version__

    return __version__


class _Encoder:
    def __init__(self) -> None:
        self.arrays: dict[str, np.ndarray] = {}

    def value(self, v: Any, path: str) -> Any:
        if isinstance(v, Model):
            return {"__model__": self.model(v, path)}
        if isinstance(v, np.ndarray):
            if v.dtype == object:
                raise TypeError(f"cannot save object array at {path!r}")
            self.arrays[path] = v
            return {"__array__": path}
        if isinstance(v, (list, tuple)):
            return {"__list__": [self.value(x, f"{path}/{i}") for i, x in enumerate(v)]}
        if isinstance(v, dict):
            if not all(isinstance(k, str) for k in v):
                raise TypeError(f"dict keys at {path!r} must be strings")
            return {"__dict__": {k: self.value(x, f"{path}/{k}") for k, x in v.items()}}
        if isinstance(v, np.generic):
            return v.item()
        if isinstance(v, np.random.Generator):
            # A Generator cannot be stored; a loaded model is re-seeded from None.
            return None
        if v is None or isinstance(v, (bool, int, float, str)):
            return v
        raise TypeError(f"cannot save a value of type {type(v).__name__} at {path!r}")

    def model(self, m: Model, path: str) -> dict[str, Any]:
        name = type(m).__name__
        if MODEL_REGISTRY.get(name) is not type(m):
            raise TypeError(f"{name} is not a registered model class (use @register_model)")
        return {
            "class": name,
            "params": self.value(m.get_params(deep=False), f"{path}/params")["__dict__"],
            "state": self.value(m._get_state(), f"{path}/state")["__dict__"],
        }


def save(model: Model, path: str | os.PathLike) -> Path:
    """Write a fitted ``model`` to ``path`` (an ``.npz`` archive), atomically.

    Returns the path written. Raises :class:`graspds.errors.NotFittedError` for an
    unfitted model and ``TypeError`` for a model whose state cannot be stored.
    """
    path = Path(path)
    enc = _Encoder()
    node = enc.model(model, "m")
    header = {
        "format": FORMAT_NAME,
        "schema_version": SCHEMA_VERSION,
        "created_by": f"graspds {_version()}",
        "model": node,
    }
    payload = dict(enc.arrays)
    payload[HEADER_KEY] = np.frombuffer(json.dumps(header).encode("utf-8"), dtype=np.uint8)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **payload)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


@dataclass(frozen=True)
class ArrayRef:
    """An archive array named by the header, not yet read: what its ``.npy`` header
    declares (``shape``, ``dtype``, ``ndim``), checked by the state spec before
    :meth:`_Decoder.read` allocates it."""

    info: MemberInfo

    @property
    def shape(self) -> tuple[int, ...]:
        return self.info.shape

    @property
    def dtype(self) -> np.dtype:
        return self.info.dtype

    @property
    def ndim(self) -> int:
        return self.info.ndim


class _Decoder:
    """Turns header entries into values; ``__model__`` entries into built models."""

    def __init__(self, archive: NpzArchive) -> None:
        self.archive = archive
        self.where = archive.where

    def fail(self, msg: str) -> ModelFileError:
        return ModelFileError(f"{self.where}: {msg}")

    def value(self, v: Any, at: str) -> Any:
        """Decoded entry ``v`` found at header path ``at``; arrays as :class:`ArrayRef`."""
        if isinstance(v, dict):
            if len(v) != 1:
                raise self.fail(f"unrecognised header entry at {at} (keys {_keys(v)})")
            (tag, inner), = v.items()
            if tag == "__array__":
                if not isinstance(inner, str) or inner == HEADER_KEY or inner not in self.archive.members:
                    raise self.fail(f"array {_short(inner)} referenced at {at} is missing")
                return ArrayRef(self.archive.members[inner])
            if tag == "__model__":
                return self.model(inner, at)
            if tag == "__list__" and isinstance(inner, list):
                return [self.value(x, f"{at}/{i}") for i, x in enumerate(inner)]
            if tag == "__dict__" and isinstance(inner, dict):
                return {k: self.value(x, f"{at}/{k}") for k, x in inner.items()}
            raise self.fail(f"unrecognised header entry at {at} (keys {_keys(v)})")
        if isinstance(v, list):
            raise self.fail(f"bare list in header at {at} (expected an encoded entry)")
        return v

    def read(self, v: Any) -> Any:
        """``v`` with every :class:`ArrayRef` (also inside lists and dicts) read."""
        if isinstance(v, ArrayRef):
            return self.archive.read(v.info.key)
        if isinstance(v, list):
            return [self.read(x) for x in v]
        if isinstance(v, dict):
            return {k: self.read(x) for k, x in v.items()}
        return v

    def model(self, node: Any, at: str) -> Model:
        if not isinstance(node, dict) or set(node) != {"class", "params", "state"}:
            raise self.fail(f"model entry at {at} must have exactly the keys class, params, state")
        name = node["class"]
        cls = MODEL_REGISTRY.get(name) if isinstance(name, str) else None
        if cls is None:
            raise self.fail(f"unknown model class {_short(name)} at {at} (not in graspds' registry)")
        for part in ("params", "state"):
            if not isinstance(node[part], dict):
                raise self.fail(f"{name} {part} at {at} must be a mapping, got {type(node[part]).__name__}")
        params = {k: self.value(v, f"{at}/params/{k}") for k, v in node["params"].items()}
        signature = {k: p for k, p in inspect.signature(cls.__init__).parameters.items() if k != "self"}
        unknown = set(params) - set(signature)
        if unknown:
            raise self.fail(f"{name} has no parameters {sorted(unknown)}")
        missing = sorted(k for k, p in signature.items() if k not in params and p.default is inspect.Parameter.empty)
        if missing:
            raise self.fail(f"{name} parameters {missing} are missing")
        # A parameter absent from the file (e.g. one added after it was written) takes its default.
        params = {k: params[k] if k in params else p.default for k, p in signature.items()}
        params = self.read(params)
        try:
            cls.validate_parameters(params)
        except GraspdsError as exc:
            raise self.fail(f"invalid parameter: {exc}") from None
        state = {k: self.value(v, f"{at}/state/{k}") for k, v in node["state"].items()}
        try:
            state = cls.check_state(params, state, self.read)
        except GraspdsError as exc:
            raise self.fail(f"inconsistent {name} state: {exc}") from None
        return self._build(cls, params, state)

    def _build(self, cls: type[Model], params: dict[str, Any], state: dict[str, Any]) -> Model:
        # Last guard: the class' own constructor and state hooks (matrix factorisations,
        # compiled-kernel warm-ups) run on data that passed the checks above; any
        # failure left is still the file's fault and is reported as such.
        try:
            model = cls(**params)
            model._set_state(state)
        except Exception as exc:  # noqa: BLE001 - see the comment above
            raise self.fail(f"inconsistent {cls.__name__} state ({type(exc).__name__}: "
                            f"{_clip(str(exc), 200)})") from None
        return model


def _clip(text: str, n: int) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _short(v: Any) -> str:
    """``repr(v)`` clipped to 60 characters (values read from a file may be huge)."""
    return _clip(repr(v), 60)


def _keys(v: dict) -> str:
    return _short(sorted(map(str, v))[:5])


def _import_model_packages() -> None:
    for name in MODEL_PACKAGES:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:  # a real missing dependency inside the package
                raise


def _open(path: str | os.PathLike) -> NpzArchive:
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise ModelFileError(f"{where}: no such model file")
    return NpzArchive(path, ModelFileError, where)


def load(path: str | os.PathLike) -> Model:
    """Read a model written by :func:`save`.

    Raises
    ------
    ModelFileError
        For a missing, truncated, corrupted, oversized, foreign (any npz/zip not
        written by graspds), pickled-object or newer-version file, invalid
        hyper-parameters or a fitted state inconsistent with them (module
        docstring); never another exception type.
    """
    _import_model_packages()
    with _open(path) as archive:
        header = read_header(archive)
        return _Decoder(archive).model(header.get("model"), "model")


@dataclass(frozen=True)
class ModelFileInfo:
    """What a model file holds, read without building the model (:func:`describe`).

    Attributes
    ----------
    path : str
    schema_version : int
    created_by : str
    model : dict
        ``{"class": name, "known": bool, "params": {...}, "state": {...}}`` with
        arrays shown as ``"<array float64 (3, 4)>"`` and nested models as such dicts.
    arrays : dict of str to str
        Every archive member (but the header): key -> ``"float64 (3, 4)"``.
    dim : int or None
        State dimension of a dynamical system (the declared length of its
        ``attractor_``), None for other models.
    """

    path: str
    schema_version: int
    created_by: str
    model: dict[str, Any]
    arrays: dict[str, str]
    dim: int | None


class ShownArray(str):
    """An array in a :class:`ModelFileInfo` summary: ``"<array float64 (3, 4)>"``, whose
    ``repr`` is the text itself (file strings are shown with ``repr``, so the two
    cannot be confused)."""

    def __repr__(self) -> str:
        return str(self)


def describe(path: str | os.PathLike) -> ModelFileInfo:
    """Inspect a model file without building the model or reading its arrays.

    Only the bounded archive directory, the ``.npy`` headers and the JSON header
    are read; no model class is instantiated and no parameter is checked, so a
    hostile file is shown as it is.

    Raises
    ------
    ModelFileError
        When the archive or the JSON header cannot be read (as :func:`load`).
    """
    _import_model_packages()
    with _open(path) as archive:
        header = read_header(archive)
        arrays = {k: m.describe() for k, m in archive.members.items() if k != HEADER_KEY}
        model = _summary(header.get("model"), archive)
        dim = None
        node = header.get("model")
        state = node.get("state") if isinstance(node, dict) else None
        ref = state.get("attractor_") if isinstance(state, dict) else None
        key = ref.get("__array__") if isinstance(ref, dict) else None
        member = archive.members.get(key) if isinstance(key, str) else None
        if member is not None and member.ndim == 1:
            dim = member.shape[0]
    return ModelFileInfo(str(path), header["schema_version"], created_by(header), model, arrays, dim)


def _summary(v: Any, archive: NpzArchive) -> Any:
    """A printable copy of header entry ``v``: tags replaced by their contents."""
    if isinstance(v, dict) and len(v) == 1:
        (tag, inner), = v.items()
        if tag == "__array__" and isinstance(inner, str):
            member = archive.members.get(inner)
            return ShownArray(f"<array {member.describe()}>" if member else "<missing array>")
        if tag == "__model__":
            return _summary(inner, archive)
        if tag == "__list__" and isinstance(inner, list):
            return [_summary(x, archive) for x in inner]
        if tag == "__dict__" and isinstance(inner, dict):
            return {k: _summary(x, archive) for k, x in inner.items()}
    if isinstance(v, dict) and {"class", "params", "state"} <= set(v):
        name = v["class"]
        return {"class": name, "known": isinstance(name, str) and name in MODEL_REGISTRY,
                "params": _summary(v["params"], archive), "state": _summary(v["state"], archive)}
    if isinstance(v, dict):
        return {str(k): _summary(x, archive) for k, x in v.items()}
    if isinstance(v, list):
        return [_summary(x, archive) for x in v]
    return v
