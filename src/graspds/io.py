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
"""

from __future__ import annotations

import importlib
import inspect
import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from .base import Model
from .errors import ModelFileError

FORMAT_NAME = "graspds-model"
SCHEMA_VERSION = 1
HEADER_KEY = "__graspds_header__"

MODEL_REGISTRY: dict[str, type[Model]] = {}

# Packages whose import registers model classes; imported (from this fixed list, never
# from a name read in a file) before a model file is decoded. Add new model packages here.
MODEL_PACKAGES = ("graspds.mixtures", "graspds.ds", "graspds.svm", "graspds.coupled", "graspds.multi")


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


class _Decoder:
    def __init__(self, arrays: Any, where: str) -> None:
        self.arrays = arrays
        self.where = where

    def fail(self, msg: str) -> ModelFileError:
        return ModelFileError(f"{self.where}: {msg}")

    def value(self, v: Any) -> Any:
        if isinstance(v, dict):
            if set(v) == {"__array__"}:
                key = v["__array__"]
                if not isinstance(key, str) or key not in self.arrays.files:
                    raise self.fail(f"array {key!r} referenced by the header is missing")
                try:
                    return self.arrays[key]
                except ValueError as exc:  # object arrays need pickle
                    raise self.fail(f"array {key!r} holds pickled objects, refused") from exc
            if set(v) == {"__model__"}:
                return self.model(v["__model__"])
            if set(v) == {"__list__"} and isinstance(v["__list__"], list):
                return [self.value(x) for x in v["__list__"]]
            if set(v) == {"__dict__"} and isinstance(v["__dict__"], dict):
                return {k: self.value(x) for k, x in v["__dict__"].items()}
            raise self.fail(f"unrecognised header entry {sorted(v)!r}")
        if isinstance(v, list):
            raise self.fail("bare list in header (expected an encoded entry)")
        return v

    def model(self, node: Any) -> Model:
        if not isinstance(node, dict) or not {"class", "params", "state"} <= set(node):
            raise self.fail("model entry lacks class/params/state")
        name = node["class"]
        cls = MODEL_REGISTRY.get(name)
        if cls is None:
            raise self.fail(f"unknown model class {name!r} (not in graspds' registry)")
        params = {k: self.value(v) for k, v in dict(node["params"]).items()}
        accepted = set(inspect.signature(cls.__init__).parameters) - {"self"}
        unknown = set(params) - accepted
        if unknown:
            raise self.fail(f"{name} has no parameters {sorted(unknown)}")
        model = cls(**params)
        state = {k: self.value(v) for k, v in dict(node["state"]).items()}
        try:
            model._set_state(state)
        except (KeyError, ValueError, TypeError, IndexError) as exc:
            raise self.fail(f"inconsistent {name} state ({exc})") from exc
        return model


def _import_model_packages() -> None:
    for name in MODEL_PACKAGES:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:  # a real missing dependency inside the package
                raise


def load(path: str | os.PathLike) -> Model:
    """Read a model written by :func:`save`.

    Raises :class:`ModelFileError` for a missing, truncated, corrupted, foreign
    (any npz/zip not written by graspds), pickled-object or newer-version file.
    """
    _import_model_packages()
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise ModelFileError(f"{where}: no such model file")
    try:
        arrays = np.load(path, allow_pickle=False)
    except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
        raise ModelFileError(f"{where}: not a graspds model file (not a readable npz: {exc})") from exc
    if not isinstance(arrays, np.lib.npyio.NpzFile):
        raise ModelFileError(f"{where}: not a graspds model file (a bare .npy array)")
    with arrays:
        try:
            if HEADER_KEY not in arrays.files:
                raise ModelFileError(f"{where}: not a graspds model file (no graspds header)")
            raw = arrays[HEADER_KEY]
            if raw.dtype != np.uint8:
                raise ModelFileError(f"{where}: corrupted header")
            header = json.loads(raw.tobytes().decode("utf-8"))
        except ModelFileError:
            raise
        except (ValueError, UnicodeDecodeError, zipfile.BadZipFile, EOFError, OSError) as exc:
            raise ModelFileError(f"{where}: corrupted or truncated model file ({exc})") from exc
        if not isinstance(header, dict) or header.get("format") != FORMAT_NAME:
            raise ModelFileError(f"{where}: not a graspds model file (format is not {FORMAT_NAME!r})")
        version = header.get("schema_version")
        if not isinstance(version, int):
            raise ModelFileError(f"{where}: corrupted header (schema_version missing)")
        if version > SCHEMA_VERSION:
            raise ModelFileError(
                f"{where}: written with schema version {version} by "
                f"{header.get('created_by', 'a newer graspds')}; this graspds reads up to "
                f"version {SCHEMA_VERSION} — upgrade graspds to load it"
            )
        try:
            return _Decoder(arrays, where).model(header.get("model"))
        except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
            if isinstance(exc, ModelFileError):
                raise
            raise ModelFileError(f"{where}: corrupted or truncated model file ({exc})") from exc
