"""One converter for user input: numbers, angles, pose arrays and boxes.

Every public function passes its arguments through here, so a bad value is reported
the same way everywhere: a :class:`~sesp.errors.ParameterError` naming the parameter.
"""

from __future__ import annotations

import math
import numbers
import re

import numpy as np

from .errors import ParameterError


def real(name: str, value: object) -> float:
    """A finite-or-not real number (range checks are the engine's)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {value!r} must be a real number")
    return float(value)


def fraction(name: str, value: object) -> float:
    """A real number strictly between 0 and 1 (a packing fraction or an increment)."""
    v = real(name, value)
    if not 0 < v < 1:
        raise ParameterError(f"{name} = {v!r} is out of range: 0 < {name} < 1")
    return v


def positive(name: str, value: object) -> float:
    """A finite real number > 0 (a stiffness, a tolerance, a time step)."""
    v = real(name, value)
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} = {v!r} must be finite and > 0")
    return v


def angle(name: str, value: object) -> float:
    """An angle in radians; strings may say '180deg', '90°', '1.5rad' or 'pi/2'."""
    if isinstance(value, str):
        text = value.strip().lower().replace(" ", "")
        m = re.fullmatch(r"([-+0-9.e]+)(deg|°)", text)
        if m:
            return math.radians(float(m.group(1)))
        m = re.fullmatch(r"([-+0-9.e]+)(rad)?", text)
        if m:
            return float(m.group(1))
        m = re.fullmatch(r"([-+0-9.e]*)\*?pi(/([0-9.e]+))?", text)
        if m:
            k = float(m.group(1)) if m.group(1) not in ("", "+", "-") else float(m.group(1) + "1")
            d = float(m.group(3)) if m.group(3) else 1.0
            return k * math.pi / d
        raise ParameterError(
            f"{name} = {value!r} is not an angle: give radians (a number or '1.5rad') "
            "or degrees ('180deg')"
        )
    return real(name, value)


def poses(name: str, value: object) -> tuple[np.ndarray, bool]:
    """An (N, 3) float64 C-contiguous array of (x, y, angle) and whether one pose was given."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be (x, y, angle) or an (N, 3) array of them") from exc
    if arr.ndim == 1 and arr.shape[0] == 3:
        return arr.reshape(1, 3), True
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ParameterError(
            f"{name} has shape {arr.shape}; it must be (x, y, angle) or an (N, 3) array"
        )
    return np.ascontiguousarray(arr), False


def box(value: object) -> tuple[float, float] | None:
    """A periodic box: None, a number L (square) or (Lx, Ly)."""
    if value is None:
        return None
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return (float(value), float(value))
    try:
        lx, ly = (float(v) for v in value)  # type: ignore[union-attr]
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"box = {value!r} must be None, L or (Lx, Ly)") from exc
    return (lx, ly)


def pose_pair(pose_a: object, pose_b: object) -> tuple[np.ndarray, np.ndarray, bool]:
    """Two pose arrays of the same length, or one pose of a against many of b (the
    native side uses that row for all, without a copy); True when both were single."""
    a, one_a = poses("pose_a", pose_a)
    b, one_b = poses("pose_b", pose_b)
    if len(a) != len(b) and len(a) != 1:
        if len(b) == 1:
            b = np.repeat(b, len(a), axis=0)
        else:
            raise ParameterError(
                f"pose_b has {len(b)} rows but pose_a has {len(a)}: give equal counts or one pose"
            )
    return a, b, one_a and one_b


def box_sides(value: object) -> tuple[float, float]:
    """A periodic box: L (square) or (Lx, Ly), finite and positive."""
    b = box(value)
    if b is None or not all(math.isfinite(v) and v > 0 for v in b):
        raise ParameterError(f"box = {value!r} must be L or (Lx, Ly) with finite sides > 0")
    return b


def count(name: str, value: object, minimum: int = 1) -> int:
    """An integer >= ``minimum`` (1: positive); floats such as 1e6 are accepted when
    they are whole."""
    kind = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
    if isinstance(value, bool):
        raise ParameterError(f"{name} = {value!r} must be {kind}")
    if isinstance(value, numbers.Integral):
        v = int(value)
    elif isinstance(value, numbers.Real) and math.isfinite(value) and float(value).is_integer():
        v = int(value)
    elif isinstance(value, str):
        try:
            v = float(value) if any(c in value for c in ".eE") else int(value)
        except ValueError:
            raise ParameterError(f"{name} = {value!r} must be {kind}") from None
        return count(name, v, minimum)
    else:
        raise ParameterError(f"{name} = {value!r} must be {kind}")
    if v < minimum or v >= 2**63:
        raise ParameterError(f"{name} = {value!r} must be {kind} below 2**63")
    return v


def seed_value(value: object) -> int:
    """A seed: an integer in [0, 2**64)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"seed = {value!r} must be an integer in [0, 2**64)")
    if not 0 <= int(value) < 2**64:
        raise ParameterError(f"seed = {value!r} must be an integer in [0, 2**64)")
    return int(value)
