"""Atomic file writes: a target is either left as it was or replaced by the complete new content.

Every write goes to a temporary file in the target's own directory (so the final rename stays on
one filesystem) and is renamed over the target with ``os.replace`` only when writing succeeded.
On any exception, including ``KeyboardInterrupt``, the temporary file is removed and the target
is untouched, so a crash never leaves a half-written result, report or figure behind.

- ``atomic_write_text(path, text)`` / ``atomic_write_bytes(path, data)`` for content in memory.
- ``atomic_path(path)`` for writers that want a file name (``fig.savefig``, ``np.savez``)::

      with atomic_path("results/fit.png") as tmp:
          fig.savefig(tmp)

  The temporary name ends with the target's suffix, so ``savefig`` picks the same format and
  ``np.savez`` does not append a second ``.npz``.

An existing target keeps its permission bits; a symlinked target is written through the link.
"""
from __future__ import annotations

import contextlib
import os
import secrets
import stat
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_path", "atomic_write_bytes", "atomic_write_text"]


def _target(path) -> Path:
    target = Path(os.path.realpath(os.fspath(path)))
    if target.is_dir():
        raise IsADirectoryError(f"{path}: is a directory; give a file name to write to")
    if not target.parent.is_dir():
        raise FileNotFoundError(f"{path}: directory {target.parent} does not exist; create it first")
    return target


def _fsync_file(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:  # some filesystems do not support fsync; the rename is still atomic
        pass
    finally:
        os.close(fd)


def _fsync_dir(directory: Path) -> None:
    if os.name != "posix":
        return
    _fsync_file(directory)


@contextlib.contextmanager
def atomic_path(path) -> Iterator[Path]:
    """Yield a fresh temporary path next to ``path``; rename it over ``path`` if the block succeeds.

    The temporary file does not exist yet: the block must create it. If the block raises, the
    temporary file (if any) is deleted and ``path`` is unchanged. If the block returns without
    creating it, ``FileNotFoundError`` is raised and ``path`` is unchanged.
    """
    target = _target(path)
    tmp = target.with_name(f".{target.name}.tmp-{secrets.token_hex(4)}{target.suffix}")
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"{path}: nothing was written to the temporary file {tmp.name}; "
                                    "the writer inside `with atomic_path(...) as tmp:` must create tmp")
        with contextlib.suppress(OSError):  # keep the mode of the file we replace
            os.chmod(tmp, stat.S_IMODE(os.stat(target).st_mode))
        _fsync_file(tmp)
        os.replace(tmp, target)
        _fsync_dir(target.parent)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path, data) -> Path:
    """Write ``data`` (bytes-like) to ``path`` atomically; return the target path."""
    if isinstance(data, str):
        raise TypeError("atomic_write_bytes needs bytes, got str; use atomic_write_text for text")
    view = memoryview(data)
    with atomic_path(path) as tmp:
        with open(tmp, "xb") as f:
            f.write(view)
    return Path(path)


def atomic_write_text(path, text: str, *, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically, encoded as given, newlines written as they are."""
    if not isinstance(text, str):
        raise TypeError(f"atomic_write_text needs str, got {type(text).__name__}; "
                        "use atomic_write_bytes for bytes")
    return atomic_write_bytes(path, text.encode(encoding))
