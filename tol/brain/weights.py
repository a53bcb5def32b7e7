"""Controller files: a brain's parameter vector, in the unit cube, with provenance.

A file is a JSON object with ``weights`` (a list of numbers in [0, 1], in the order of
:class:`tol.brain.cpg.CPGNetwork`) and anything else worth keeping: the genome, the
command, seed and fitness that produced it. A bare JSON list is accepted too.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from tol.core.errors import InputError
from tol.core.shipped import LEARNED, find, names
from tol.core.text import parse_problem
from tol.core.writing import write_atomic


def load_weights(path: str | Path, n: int | None = None) -> np.ndarray:
    """Read a controller file (or a shipped learned controller by its robot's name,
    ``spider9``) and check its length against ``n`` when given."""
    found = find(path, LEARNED, ".json")
    if found is None:
        raise InputError(f"{path}: no such weights file (shipped: "
                         f"{', '.join(names(LEARNED, '.json'))})")
    path = found
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError):
        raise InputError(f"{path}: not a JSON weights file") from None
    except ValueError as e:  # an integer longer than Python reads
        raise InputError(f"{path}: not a weights file ({parse_problem(e)})") from None
    values = data.get("weights") if isinstance(data, dict) else data
    if not isinstance(values, list) or not all(
            isinstance(v, float) or (isinstance(v, int) and not isinstance(v, bool)
                                     and abs(v) <= 1) for v in values):
        raise InputError(f"{path}: 'weights' must be a list of numbers from 0 to 1")
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{path}: weights contain NaN or infinity")
    w = np.array(values, dtype=float)
    if n is not None and len(w) != n:
        raise InputError(f"{path}: {len(w)} weights, but this body's brain takes {n}")
    if ((w < 0) | (w > 1)).any():
        raise InputError(f"{path}: weights must lie in the unit cube [0, 1]")
    return w


def save_weights(path: str | Path, weights: np.ndarray, **meta: Any) -> Path:
    """Write a controller file with its provenance."""
    body = {"weights": [float(v) for v in np.asarray(weights, dtype=float)], **meta}
    return write_atomic(path, json.dumps(body, indent=2) + "\n")
