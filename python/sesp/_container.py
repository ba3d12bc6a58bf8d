"""Files that are data, never code: packing checkpoints and a study's task results.

A container is a zip archive (stored, not compressed) of three kinds of member:

- ``sesp.json``, the manifest: the container's ``kind``, the sesp version, a JSON
  ``header`` (numbers, strings, lists, dicts) and, per data member, its size and
  SHA-256;
- ``sesp.sha256``, the SHA-256 of the manifest's bytes;
- ``data/<name>``, the binary members (Parquet tables, the engine's postcard bytes,
  little-endian arrays).

Reading checks, before anything is used, that the archive parses, that it holds exactly
those members, that the manifest's hash and every member's size and hash match, and
that the kind is the one asked for. The manifest binds the header to the members: a
member swapped in from another file, a truncated file or a flipped bit is refused with a
:class:`~sesp.errors.ParameterError`, and nothing in the file is ever executed (no
pickle). Written atomically (:func:`sesp._files.atomic_write`).
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path

from . import _sesp
from ._files import atomic_write
from .errors import ParameterError

FORMAT = "sesp container 1"
MANIFEST = "sesp.json"
DIGEST = "sesp.sha256"
PREFIX = "data/"
# fixed member times: the same content gives the same bytes
_EPOCH = (1980, 1, 1, 0, 0, 0)


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def dumps(kind: str, header: dict, members: dict[str, bytes]) -> bytes:
    """The container of ``header`` (JSON-ready) and ``members`` (name -> bytes)."""
    manifest = {
        "format": FORMAT,
        "kind": kind,
        "sesp_version": _sesp.__version__,
        "header": header,
        "members": {k: {"bytes": len(v), "sha256": _sha256(v)} for k, v in members.items()},
    }
    text = json.dumps(manifest, sort_keys=True).encode()
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_STORED) as z:
        for name, data in [(MANIFEST, text), (DIGEST, _sha256(text).encode())] + [
            (PREFIX + k, v) for k, v in members.items()
        ]:
            z.writestr(zipfile.ZipInfo(name, _EPOCH), data)
    return buf.getvalue()


def write(path: str | Path, kind: str, header: dict, members: dict[str, bytes]) -> Path:
    """Writes the container atomically to ``path``."""
    return atomic_write(path, dumps(kind, header, members))


def loads(data: bytes, kind: str, name: str, where: str) -> tuple[dict, dict[str, bytes]]:
    """The header and members of a container of ``kind``; anything else is a
    ParameterError on parameter ``name`` (= ``where``, the path) saying what is wrong."""

    def refuse(why: str) -> ParameterError:
        return ParameterError(f"{name} = {where!r} is not a readable sesp {kind} file: {why}")

    try:
        z = zipfile.ZipFile(io.BytesIO(data))
        infos = {i.filename: i for i in z.infolist()}
    except (zipfile.BadZipFile, zipfile.LargeZipFile, ValueError, OSError, EOFError) as e:
        raise refuse(f"not a sesp container ({e})") from None
    if MANIFEST not in infos or DIGEST not in infos:
        raise refuse("no manifest (not written by this sesp, or damaged)")

    def member(n: str, size: int | None = None) -> bytes:
        info = infos[n]
        if info.compress_type != zipfile.ZIP_STORED or (
            size is not None and info.file_size != size
        ):
            raise refuse(f"member {n!r} does not match its manifest")
        try:
            return z.read(info)
        except (zipfile.BadZipFile, ValueError, OSError, EOFError, NotImplementedError) as e:
            raise refuse(f"member {n!r} is damaged ({e})") from None

    text = member(MANIFEST)
    if member(DIGEST).decode("ascii", "replace") != _sha256(text):
        raise refuse("its manifest does not match its checksum (the file is damaged)")
    try:
        manifest = json.loads(text)
    except (UnicodeDecodeError, json.JSONDecodeError) as e:  # pragma: no cover - hashed
        raise refuse(f"its manifest does not parse ({e})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise refuse(f"format {manifest.get('format')!r}, not {FORMAT!r}")
    if manifest.get("kind") != kind:
        raise refuse(f"it holds a {manifest.get('kind')!r}")
    listed = manifest.get("members")
    if not isinstance(listed, dict) or not isinstance(manifest.get("header"), dict):
        raise refuse("its manifest lacks its header or members")
    present = {n[len(PREFIX) :] for n in infos if n.startswith(PREFIX)}
    extra = set(infos) - {MANIFEST, DIGEST} - {PREFIX + n for n in present}
    if present != set(listed) or extra:
        raise refuse("its members are not the ones its manifest lists")
    out = {}
    for n, spec in listed.items():
        blob = member(PREFIX + n, int(spec["bytes"]))
        if _sha256(blob) != spec["sha256"]:
            raise refuse(f"member {n!r} does not match its checksum (the file is damaged)")
        out[n] = blob
    return manifest["header"], out


def read(path: str | Path, kind: str, name: str) -> tuple[dict, dict[str, bytes]]:
    """:func:`loads` of the file at ``path``."""
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise ParameterError(f"{name} = {str(path)!r} cannot be read ({e})") from None
    return loads(data, kind, name, str(path))
