"""Result files: atomic writes with provenance, and verified reads.

Every result is written to a temporary file in its destination folder and then
moved into place with ``os.replace``, so a crash never leaves a half-written
file under its real name. Every result carries provenance: the SHA-256 of each
input file and of the parameters, the package version and the UTC time, plus a
checksum of its own payload so that a truncated or edited file is detected on
read (``ResultError``) instead of being used silently.

Formats
-------
``.npz``  arrays; the provenance is stored as JSON in the key ``__provenance__``
          and the payload checksum in ``__payload_sha256__``.
``.json`` objects; provenance under the key ``_provenance``.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import logging
import os
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pipeline import __version__
from pipeline.core import memo
from pipeline.core.errors import ResultError

RESULTS = Path(os.environ.get("WHEELSQUEAL_RESULTS", "results"))


def file_sha256(path: str | os.PathLike) -> str:
    """Return the hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    return obj


def _display_path(p: str | os.PathLike) -> str:
    """Path relative to the working directory when inside it (provenance is clone-independent)."""
    p = Path(p)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def params_sha256(params: Mapping[str, Any]) -> str:
    """Return the SHA-256 of parameters in canonical JSON form."""
    text = json.dumps(_jsonable(params), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def provenance(
    inputs: Iterable[str | os.PathLike] = (), params: Mapping[str, Any] | None = None
) -> dict:
    """Describe where a result came from.

    Parameters
    ----------
    inputs
        Files the result was computed from (parameter files, meshes, upstream
        results); each is hashed.
    params
        The parameters actually used (after defaults and validation).
    """
    files = {_display_path(p): file_sha256(p) for p in inputs}
    params = dict(params or {})
    combined = hashlib.sha256(
        json.dumps([files, params_sha256(params)], sort_keys=True).encode()
    ).hexdigest()
    return {
        "inputs": files,
        "params": _jsonable(params),
        "params_sha256": params_sha256(params),
        "inputs_sha256": combined,
        "version": __version__,
        "time_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
    }


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; move it into place on success.

    On any exception the temporary file is removed and ``path`` is untouched. The
    file is noted as an output of the command (pipeline.core.memo).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{path.name}.", suffix=".part" + path.suffix, dir=path.parent
    )
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        # mkstemp creates 0600; give the result the usual permissions (0666 less umask)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
        memo.note_written(path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _payload_sha256(arrays: Mapping[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for key in sorted(arrays):
        a = np.ascontiguousarray(arrays[key])
        h.update(key.encode())
        h.update(str(a.dtype).encode())
        h.update(repr(a.shape).encode())
        h.update(a.tobytes() if a.dtype != object else repr(a.tolist()).encode())
    return h.hexdigest()


def write_npz(path: str | os.PathLike, arrays: Mapping[str, Any], prov: Mapping[str, Any]) -> Path:
    """Atomically write arrays and provenance to ``path`` (a ``.npz``)."""
    arrays = {k: np.asarray(v) for k, v in arrays.items()}
    for k, a in arrays.items():
        if a.dtype == object:
            raise TypeError(
                f"array {k!r} has dtype object; store strings as a fixed-width str array"
            )
    payload = _payload_sha256(arrays)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            np.savez(
                f,
                __provenance__=np.array(json.dumps(_jsonable(prov))),
                __payload_sha256__=np.array(payload),
                **arrays,
            )
    return Path(path)


def read_npz(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], dict]:
    """Read a result written by :func:`write_npz`, verifying its checksum.

    Returns
    -------
    arrays, provenance
    """
    path = Path(path)
    if not path.exists():
        raise ResultError(f"{path}: missing; build it with `make {path}`")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # zipfile, ValueError, OSError: all mean unreadable
        raise ResultError(
            f"{path}: unreadable or truncated ({exc.__class__.__name__}: {exc}); "
            "delete it and rebuild"
        ) from exc
    try:
        prov = json.loads(str(arrays.pop("__provenance__")))
        stored = str(arrays.pop("__payload_sha256__"))
    except KeyError as exc:
        raise ResultError(f"{path}: has no provenance; not written by this pipeline") from exc
    if _payload_sha256(arrays) != stored:
        raise ResultError(f"{path}: payload checksum mismatch (corrupted); delete it and rebuild")
    return arrays, prov


def write_json(
    path: str | os.PathLike, obj: Mapping[str, Any], prov: Mapping[str, Any] | None = None
) -> Path:
    """Atomically write a JSON object, with provenance under ``_provenance``.

    Without ``prov`` the provenance names no inputs (:func:`provenance` of nothing);
    every result carries one, so that :func:`read_json` can refuse a file without it.
    """
    data = dict(_jsonable(obj))
    prov = provenance() if prov is None else prov
    # checksum of the payload (everything but the provenance), verified by read_json
    data["_provenance"] = {**_jsonable(prov), "payload_sha256": _json_payload_sha256(data)}
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    return Path(path)


def read_json(path: str | os.PathLike) -> dict:
    """Read a JSON result written by :func:`write_json`, verifying its checksum.

    A missing or malformed file, one without its ``_provenance`` block, or one whose
    payload does not match the checksum stored there raises ``ResultError``.
    """
    path = Path(path)
    if not path.exists():
        raise ResultError(f"{path}: missing; build it with `make {path}`")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ResultError(f"{path}: malformed JSON ({exc}); delete it and rebuild") from exc
    prov = data.get("_provenance") if isinstance(data, dict) else None
    stored = prov.get("payload_sha256") if isinstance(prov, dict) else None
    if stored is None:
        raise ResultError(
            f"{path}: has no valid provenance (edited or not written by this pipeline); "
            "delete it and rebuild"
        )
    if _json_payload_sha256(data) != stored:
        raise ResultError(
            f"{path}: payload checksum mismatch (edited or corrupted); delete it and rebuild"
        )
    return data


def _json_payload_sha256(data: Mapping[str, Any]) -> str:
    """SHA-256 of a JSON object's canonical text, without its ``_provenance``."""
    body = {k: v for k, v in data.items() if k != "_provenance"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def write_summary(
    stage: str,
    values: Mapping[str, float | int | str],
    prov: Mapping[str, Any],
    results: str | os.PathLike | None = None,
) -> Path:
    """Write ``results/<stage>/summary.json``: flat, named, SI headline numbers.

    Keys carry their unit (``f_hz_2_0``, ``CS_circuit_F``); values are scalars.
    """
    for k, v in values.items():
        if isinstance(v, (Mapping, list, tuple, np.ndarray)) and not isinstance(v, str):
            raise TypeError(f"summary value {k!r} is not a scalar")
    root = Path(results) if results is not None else RESULTS
    return write_json(root / stage / "summary.json", values, prov)


class _DropSkfemTagWarning:
    """Logging filter: drop scikit-fem's "Failure to parse tags from meshio." only."""

    def filter(self, record) -> bool:
        return "Failure to parse tags from meshio" not in record.getMessage()


@contextlib.contextmanager
def quiet_skfem_tag_parsing():
    """Silence one scikit-fem warning while a gmsh mesh is converted (skfem.io.meshio).

    scikit-fem tries to turn gmsh's physical groups into its own subdomains and
    boundaries and warns when it cannot: on quadratic meshes (line3, triangle6,
    tetra10) it matches gmsh's facets by all their nodes, mid-side nodes
    included, against its own vertex-only facets, finds none and gives up. The pipeline does not
    use that result: it reads every physical group itself from meshio's data
    (pipeline.modal.axisym, pipeline.modal.solid3d), so the warning says nothing about its
    meshes and is dropped here, at the one call that produces it.
    """
    logger = logging.getLogger("skfem.io.meshio")
    f = _DropSkfemTagWarning()
    logger.addFilter(f)
    try:
        yield
    finally:
        logger.removeFilter(f)
