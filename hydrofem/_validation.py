"""Input checks shared by the whole package.

Every public constructor and function validates its physical inputs with these helpers, so a
bad value fails early with a :class:`ValueError` that names the parameter and the accepted range,
instead of producing a NaN (or a traceback from deep inside NGSolve) later.
"""

from __future__ import annotations

import math

import numpy as np


def require_positive(name: str, value, unit: str = "") -> float:
    """Return ``value`` as a float if it is finite and > 0, else raise ``ValueError``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number{_u(unit)}, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0{_u(unit)}, got {value!r}")
    return v


def require_nonnegative(name: str, value, unit: str = "") -> float:
    """Return ``value`` as a float if it is finite and >= 0, else raise ``ValueError``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number >= 0{_u(unit)}, got {value!r}") from None
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be a finite number >= 0{_u(unit)}, got {value!r}")
    return v


def require_positive_array(name: str, values, unit: str = "") -> np.ndarray:
    """Return ``values`` as a float ndarray (at least 1-D) if every entry is finite and > 0."""
    a = np.atleast_1d(np.asarray(values, dtype=float))
    if a.size == 0:
        raise ValueError(f"{name} must not be empty")
    bad = ~np.isfinite(a) | (a <= 0.0)
    if bad.any():
        first = a[bad].flat[0]
        raise ValueError(
            f"{name} must be finite and > 0{_u(unit)}; {int(bad.sum())} value(s) are not "
            f"(first: {first!r})"
        )
    return a


def require_position(name: str, value, allow_tip: bool = False) -> float:
    """Return a normalised axial position as float, requiring 0 < value < 1 (x = 0, 1: clamps).

    With ``allow_tip=True`` (a clamped-free beam, whose x = 1 is the free tip) 0 < value <= 1.
    """
    upper = "1]" if allow_tip else "1)"
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a number in the interval (0, {upper}, got {value!r}"
        ) from None
    if not (0.0 < v < 1.0 or (allow_tip and v == 1.0)):
        ends = "0 is the clamp, 1 the free tip" if allow_tip else "0 and 1 are the clamps"
        kind = "half-open" if allow_tip else "open"
        raise ValueError(
            f"{name} must lie in the {kind} interval (0, {upper} (normalised by the beam "
            f"length; {ends}), got {value!r}"
        )
    return v


def require_count(name: str, value, minimum: int = 1) -> int:
    """Return ``value`` as an int if it is an integer >= ``minimum``."""
    if isinstance(value, bool) or int(value) != value or int(value) < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _u(unit: str) -> str:
    return f" (in {unit})" if unit else ""
