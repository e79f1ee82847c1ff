"""On-disk cache with validation: atomic writes, checksummed ``.npz`` payloads.

A cache file that is truncated, corrupt or from another format version is detected
(:class:`~harness.errors.CacheError`) so callers rebuild it instead of trusting it.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from harness.errors import CacheError

CACHE_ENV = "HARNESS_CACHE_DIR"
FORMAT_VERSION = 1


def cache_dir(sub: str = "") -> Path:
    """The user's cache directory (``$HARNESS_CACHE_DIR`` or the platform default)."""
    root = os.environ.get(CACHE_ENV)
    if not root:
        import platformdirs

        root = platformdirs.user_cache_dir("vessel-harness")
    path = Path(root) / sub if sub else Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


def key_digest(key: Any) -> str:
    """A stable short hash of a JSON-able key (source + parameters)."""
    text = json.dumps(key, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write via a temporary file in the same folder and rename: never half-written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def _digest_arrays(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        arr = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(arr.dtype).encode())
        h.update(repr(arr.shape).encode())
        h.update(arr.tobytes())
    return h.hexdigest()


def save_arrays(path: str | Path, meta: dict[str, Any] | None = None, **arrays: np.ndarray) -> None:
    """Save arrays with a checksum and metadata, atomically."""
    import io

    arrays = {k: np.asarray(v) for k, v in arrays.items()}
    header = {"format": FORMAT_VERSION, "sha256": _digest_arrays(arrays), "meta": meta or {}}
    buf = io.BytesIO()
    np.savez(buf, __header__=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8), **arrays)
    atomic_write_bytes(path, buf.getvalue())


def load_arrays(path: str | Path, expect_meta: dict[str, Any] | None = None
                ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Load and verify arrays saved by :func:`save_arrays`; :class:`CacheError` if not valid."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(bytes(data["__header__"]).decode())
            arrays = {k: data[k] for k in data.files if k != "__header__"}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, json.JSONDecodeError,
            UnicodeDecodeError) as exc:
        raise CacheError(f"cache file {path} is unreadable ({type(exc).__name__}: {exc})") from exc
    if header.get("format") != FORMAT_VERSION:
        raise CacheError(f"cache file {path} has format {header.get('format')}, expected {FORMAT_VERSION}")
    if header.get("sha256") != _digest_arrays(arrays):
        raise CacheError(f"cache file {path} failed its checksum")
    meta = header.get("meta", {})
    if expect_meta is not None and json.loads(json.dumps(expect_meta, default=str)) != meta:
        raise CacheError(f"cache file {path} was built for other parameters")
    return arrays, meta
