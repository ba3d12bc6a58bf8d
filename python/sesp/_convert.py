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
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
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

        def bad(why: str = "") -> ParameterError:
            return ParameterError(
                f"{name} = {value!r} is not an angle{why}: give radians (a number, "
                "'1.5rad' or 'pi/2') or degrees ('180deg')"
            )

        def number(t: str) -> float:
            try:
                return float(t)
            except ValueError:
                raise bad() from None

        m = re.fullmatch(r"([-+0-9.e]+)(deg|°)", text)
        if m:
            return math.radians(number(m.group(1)))
        m = re.fullmatch(r"([-+0-9.e]+)(rad)?", text)
        if m:
            return number(m.group(1))
        m = re.fullmatch(r"([-+0-9.e]*)\*?pi(/([0-9.e]+))?", text)
        if m:
            sign = m.group(1)
            k = number(sign) if sign not in ("", "+", "-") else number(sign + "1")
            d = number(m.group(3)) if m.group(3) else 1.0
            if d == 0:
                raise bad(" (division by zero)")
            return k * math.pi / d
        raise bad()
    return real(name, value)


def real_array(name: str, value: object, what: str) -> np.ndarray:
    """``value`` as a float64 array: numbers only (a complex entry would lose its
    imaginary part, a string or a bool is no coordinate)."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be {what}") from exc
    if raw.dtype.kind == "c":
        raise ParameterError(f"{name} has complex entries; it must be {what}, real numbers")
    if raw.dtype.kind not in "iuf" and not (raw.dtype.kind == "O" or raw.size == 0):
        raise ParameterError(f"{name} holds {raw.dtype} entries; it must be {what}, real numbers")
    try:
        if raw.dtype.kind == "O" and any(
            isinstance(v, bool | str | bytes) or not isinstance(v, numbers.Real)
            for v in raw.ravel()
        ):
            raise TypeError
        return np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be {what}, real numbers") from exc


def poses(name: str, value: object) -> tuple[np.ndarray, bool]:
    """An (N, 3) float64 C-contiguous array of (x, y, angle) and whether one pose was given."""
    arr = real_array(name, value, "(x, y, angle) or an (N, 3) array of them")
    if arr.ndim == 1 and arr.shape[0] == 3:
        return arr.reshape(1, 3), True
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ParameterError(
            f"{name} has shape {arr.shape}; it must be (x, y, angle) or an (N, 3) array"
        )
    return np.ascontiguousarray(arr), False


def _side(v: object) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool | np.bool_)


def box(value: object) -> tuple[float, float] | None:
    """A periodic box: None, a number L (square) or (Lx, Ly) of numbers. A string is
    refused, not read character by character ("88" is no 8 x 8 box)."""
    if value is None:
        return None
    if _side(value):
        return (float(value), float(value))
    bad = ParameterError(f"box = {value!r} must be None, a number L or a pair (Lx, Ly) of numbers")
    if isinstance(value, str | bytes | dict):
        raise bad
    try:
        sides = list(value)  # type: ignore[call-overload]
    except TypeError:
        raise bad from None
    if len(sides) != 2 or not all(_side(v) for v in sides):
        raise bad
    return (float(sides[0]), float(sides[1]))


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
    if isinstance(value, bool | np.bool_):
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


def counts(name: str, value: object, n: int) -> list[int]:
    """``n`` non-negative integers, one per shape (one int for one shape); each below
    2**63 (what the engine counts in)."""
    what = f"{n} non-negative integer{'s' if n > 1 else ''}, one per shape"
    if isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_):
        items = [value]
    elif isinstance(value, str | bytes | dict | bool | np.bool_) or value is None:
        raise ParameterError(f"{name} = {value!r} must be {what}")
    else:
        try:
            items = list(value)  # type: ignore[call-overload]
        except TypeError:
            raise ParameterError(f"{name} = {value!r} must be {what}") from None
    if len(items) != n:
        raise ParameterError(f"{name} = {value!r} must be {what}")
    out = []
    for k, v in enumerate(items):
        if isinstance(v, str | bytes):
            raise ParameterError(f"{name}[{k}] = {v!r} must be a non-negative integer")
        out.append(count(f"{name}[{k}]", v, minimum=0))
    return out


def path(name: str, value: object):
    """A file path (str or os.PathLike) as a Path."""
    import os
    from pathlib import Path

    if isinstance(value, str | os.PathLike) and str(value) != "":
        return Path(value)
    raise ParameterError(f"{name} = {value!r} must be a file path (str or os.PathLike)")


def new_file(name: str, value: object):
    """A path a result will be written to, checked before any work: its folder exists
    and it is not a folder itself."""
    p = path(name, value)
    parent = p.parent if str(p.parent) else p.cwd()
    if not parent.is_dir():
        raise ParameterError(f"{name} = {str(p)!r}: the folder {str(parent)!r} does not exist")
    if p.is_dir():
        raise ParameterError(f"{name} = {str(p)!r} is a folder; give a file path")
    return p


def new_folder(name: str, value: object):
    """A folder results will be written into (made if missing), checked before any work:
    not an existing file, and its parent exists."""
    p = path(name, value)
    if p.exists() and not p.is_dir():
        raise ParameterError(f"{name} = {str(p)!r} is a file, not a folder")
    parent = p.absolute().parent
    if not p.exists() and not parent.is_dir():
        raise ParameterError(f"{name} = {str(p)!r}: the folder {str(parent)!r} does not exist")
    return p


def seed_value(value: object) -> int:
    """A seed: an integer in [0, 2**64)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"seed = {value!r} must be an integer in [0, 2**64)")
    if not 0 <= int(value) < 2**64:
        raise ParameterError(f"seed = {value!r} must be an integer in [0, 2**64)")
    return int(value)


def memory(name: str, value: object, need: float, what: str) -> None:
    """Refuses a request estimated to take ``need`` bytes when that is more than the
    engine's share (``sesp_core::memory::SHARE``) of what this process has left."""
    from . import _sesp

    left = _sesp.available_memory()
    if left is None:
        return
    allowed = _sesp.MEMORY_SHARE * left
    if math.isfinite(need) and need <= allowed:
        return
    raise ParameterError(
        f"{name} = {value!r} is out of range: {what} needs about {_human(need)}, more "
        f"than {100 * _sesp.MEMORY_SHARE:.0f} % of the {_human(left)} this process has left"
    )


def _human(b: float) -> str:
    if not math.isfinite(b):
        return "an unbounded amount"
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if b < 1000 or unit == "PB":
            return f"{b:.3g} {unit}"
        b /= 1000
    return f"{b:.3g} PB"  # pragma: no cover
