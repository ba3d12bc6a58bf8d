"""Damaging files for the reader tests: every reader of a file sesp wrote must give the
same data back or a sesp error, never a different answer, a foreign exception or a
crash (issue #31: of 200 single-bit flips in a Configuration file, 127 read back as
silently different poses)."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

import sesp


def flipped(data: bytes, bit: int) -> bytes:
    """``data`` with one bit flipped."""
    b = bytearray(data)
    b[bit // 8] ^= 1 << (bit % 8)
    return bytes(b)


def outcome(read: Callable[[Path], object], path: Path, same: Callable[[object], bool]) -> str:
    """Reads ``path``: "same" (the data written), "refused" (a sesp error, or a warning
    that the data cannot be verified), or raises AssertionError for anything else (a
    different answer, a foreign exception)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            got = read(path)
        except (sesp.SespError, UserWarning):
            return "refused"
        except BaseException as e:  # noqa: BLE001 - the point of the test
            raise AssertionError(f"{type(e).__name__}: {e}") from e
    assert same(got), "a damaged file read back as other data"
    return "same"


def flip_bits(
    data: bytes,
    path: Path,
    read: Callable[[Path], object],
    same: Callable[[object], bool],
    flips: int = 200,
    seed: int = 0,
) -> dict[str, int]:
    """Writes ``flips`` copies of ``data`` with one random bit flipped each to ``path``
    and reads each; returns the count of each outcome (see :func:`outcome`)."""
    rng = np.random.default_rng(seed)
    counts = {"same": 0, "refused": 0}
    for bit in rng.integers(0, 8 * len(data), flips):
        path.write_bytes(flipped(data, int(bit)))
        counts[outcome(read, path, same)] += 1
    return counts
