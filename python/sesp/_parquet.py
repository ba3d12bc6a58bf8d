"""Parquet files with a checksum: sesp's metadata (JSON under the key ``sesp``), a
SHA-256 of that text and of the table's data (under ``sesp_sha256``), and a seal over
the whole file's bytes (under ``sesp_file_sha256``), all verified on read; the seal
before any Parquet reader sees the bytes.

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

from .errors import InternalError, ParameterError

META = "sesp"
CHECKSUM = "sesp_sha256"
#: the seal: the SHA-256 of the whole file with this value's digest zeroed, under SEAL_KEY
SEAL_KEY = "sesp_file_sha256"
SEAL_MARK = b"sesp-file-sha256:"
_ZEROS = b"0" * 64
#: metadata keys a sesp Parquet file may hold (polars adds the Arrow schema)
KNOWN_KEYS = {META, CHECKSUM, SEAL_KEY, "ARROW:schema"}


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


def _seal_at(data: bytes) -> int | None:
    """Offset of the seal's digest in ``data`` (the last seal mark), else None."""
    k = data.rfind(SEAL_MARK)
    if k < 0 or k + len(SEAL_MARK) + 64 > len(data):
        return None
    return k + len(SEAL_MARK)


def _sealed_digest(data: bytes, at: int) -> bytes:
    return hashlib.sha256(data[:at] + _ZEROS + data[at + 64 :]).hexdigest().encode()


def to_bytes(table: pl.DataFrame, meta: dict) -> bytes:
    """The Parquet file of ``table`` with ``meta`` as JSON, the checksum of both, and
    the seal: a SHA-256 of the whole file (its own digest zeroed), written into the
    footer's metadata in place of zeros of the same length, so that the file stays
    plain Parquet and is verified before any Parquet reader parses it (a damaged
    footer could make the reader allocate without bound and abort the process)."""
    text = json.dumps(meta)
    metadata = {
        META: text,
        CHECKSUM: checksum(text, table),
        SEAL_KEY: (SEAL_MARK + _ZEROS).decode(),
    }
    buf = io.BytesIO()
    table.write_parquet(buf, metadata=metadata)
    data = buf.getvalue()
    at = _seal_at(data)
    if at is None or data[at : at + 64] != _ZEROS:
        raise InternalError("the Parquet writer did not keep the seal's metadata verbatim")
    return data[:at] + _sealed_digest(data, at) + data[at + 64 :]


def write(table: pl.DataFrame, target, meta: dict) -> None:
    """Writes :func:`to_bytes` to ``target`` (a path or a binary file)."""
    data = to_bytes(table, meta)
    if hasattr(target, "write"):
        target.write(data)
    else:
        Path(target).write_bytes(data)


def read(source, name: str = "path") -> tuple[dict, pl.DataFrame]:
    """The metadata and table of a file :func:`write` wrote (``source``: a path or
    bytes), checked against its checksum."""
    where = "<bytes>" if isinstance(source, bytes | bytearray) else str(source)
    if not isinstance(source, bytes | bytearray) and not Path(source).is_file():
        raise ParameterError(f"{name} = {where!r} is not a file")

    def refuse(why: str) -> ParameterError:
        return ParameterError(f"{name} = {where!r} is not a readable sesp Parquet file: {why}")

    data = bytes(source) if isinstance(source, bytes | bytearray) else Path(source).read_bytes()
    at = _seal_at(data)
    if at is not None:
        if data[at : at + 64] != _sealed_digest(data, at):
            raise refuse("its bytes do not match their seal (the file is damaged)")
    elif SEAL_KEY.encode() in data:
        raise refuse("its seal is damaged")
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
