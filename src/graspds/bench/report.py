"""The JSON report every bench writes, and the machine facts it records.

Format (DESIGN.md, "Results")::

    {"suite": str, "version": str, "machine": {...}, "rows": [{...}, ...], "summary": {...}}

Rows and summary hold plain numbers and strings only.
"""

from __future__ import annotations

import json
import math
import os
import platform
from pathlib import Path
from typing import Any

import numpy as np


def machine_info() -> dict[str, Any]:
    """Facts about the machine a bench ran on (CPU count, platform, library versions)."""
    import numba
    import scipy
    import sklearn

    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "scikit_learn": sklearn.__version__,
        "numba": numba.__version__,
    }


def _plain(value: Any) -> Any:
    """Convert NumPy scalars/arrays to JSON numbers/lists; NaN and inf become None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_report(
    suite: str, rows: list[dict[str, Any]], summary: dict[str, Any], path: str | os.PathLike
) -> dict[str, Any]:
    """Write a bench report to ``path`` (parents created) and return it as a dict."""
    from .. import __version__

    report = {
        "suite": suite,
        "version": __version__,
        "machine": machine_info(),
        "rows": _plain(rows),
        "summary": _plain(summary),
    }
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=2) + "\n")
    return report
