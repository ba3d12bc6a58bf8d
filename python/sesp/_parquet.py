"""Parquet files with a checksum: sesp's metadata (JSON under the key ``sesp``) and a
SHA-256 of that text and of the table's data (under ``sesp_sha256``), verified on read.

Parquet's own page checksums are optional and polars neither writes nor checks them:
of 200 single-bit flips in a configuration file, 127 read back as silently different
poses (issue #31). The hash covers every column's values in a canonical form (name,
dtype, null mask, little-endian values), so a file read back is the table written or an
error. Any failure to read (polars errors, its Rust panics, bad JSON) is a
:class:`~sesp.errors.ParameterError` naming the path.
"""

from __future__ import annotations

import hashlib
import io
import json
import warnings
from pathlib import Path

import numpy as np
import polars as pl

from .errors import ParameterError

META = "sesp"
CHECKSUM = "sesp_sha256"
#: metadata keys a sesp Parquet file may hold (polars adds the Arrow schema)
KNOWN_KEYS = {META, CHECKSUM, "ARROW:schema"}


def _column_bytes(s: pl.Series) -> bytes:
    nulls = s.is_null().to_numpy().astype(np.uint8).tobytes()
    head = f"{s.name}\0{s.dtype}\0{len(s)}\0".encode()
    if s.dtype == pl.Boolean:
        vals = s.fill_null(False).cast(pl.UInt8).to_numpy().tobytes()
    elif s.dtype.is_numeric():
        arr = s.fill_null(0).to_numpy()
        vals = np.ascontiguousarray(arr, dtype=arr.dtype.newbyteorder("<")).tobytes()
    elif s.dtype in (pl.String, pl.Utf8):
        vals = b"".join(
            len(v).to_bytes(8, "little") + v for v in (x.encode() for x in s.fill_null(""))
        )
    else:  # lists, structs: their values' exact reprs
        vals = repr(s.to_list()).encode()
    return head + nulls + vals


def checksum(text: str, table: pl.DataFrame) -> str:
    """SHA-256 of the metadata text and of every column of ``table``."""
    h = hashlib.sha256(b"sesp parquet checksum 1\0")
    h.update(text.encode())
    for c in table.columns:
        h.update(_column_bytes(table[c]))
    return h.hexdigest()


def write(table: pl.DataFrame, target, meta: dict) -> None:
    """Writes ``table`` to ``target`` (a path or a binary file) with ``meta`` as JSON
    and the checksum of both."""
    text = json.dumps(meta)
    table.write_parquet(target, metadata={META: text, CHECKSUM: checksum(text, table)})


def to_bytes(table: pl.DataFrame, meta: dict) -> bytes:
    """:func:`write` into bytes."""
    buf = io.BytesIO()
    write(table, buf, meta)
    return buf.getvalue()


def read(source, name: str = "path") -> tuple[dict, pl.DataFrame]:
    """The metadata and table of a file :func:`write` wrote (``source``: a path or
    bytes), checked against its checksum."""
    where = "<bytes>" if isinstance(source, bytes | bytearray) else str(source)
    if not isinstance(source, bytes | bytearray) and not Path(source).is_file():
        raise ParameterError(f"{name} = {where!r} is not a file")

    def refuse(why: str) -> ParameterError:
        return ParameterError(f"{name} = {where!r} is not a readable sesp Parquet file: {why}")

    data = bytes(source) if isinstance(source, bytes | bytearray) else Path(source).read_bytes()
    try:
        meta = pl.read_parquet_metadata(io.BytesIO(data))
        table = pl.read_parquet(io.BytesIO(data))
    except (Exception, pl.exceptions.PanicException) as e:  # a damaged file, any way
        raise refuse(f"{type(e).__name__}: {e}") from None
    if META not in meta:
        raise refuse("no sesp metadata")
    text = meta[META]
    try:
        parsed = json.loads(text)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise refuse(f"its metadata does not parse ({e})") from None
    if not isinstance(parsed, dict):
        raise refuse("its metadata is not a table of fields")
    if CHECKSUM in meta:
        if meta[CHECKSUM] != checksum(text, table):
            raise refuse("its data do not match their checksum (the file is damaged)")
    elif set(meta) - KNOWN_KEYS:
        raise refuse(f"unexpected metadata keys {sorted(set(meta) - KNOWN_KEYS)} (damaged?)")
    else:
        warnings.warn(
            f"{name} = {where!r} has no checksum (written by an older sesp): its data "
            "cannot be verified",
            UserWarning,
            stacklevel=3,
        )
    return parsed, table
