"""Output paths judged before any computing: never an input, writable, owned by one run, never a
finished result overwritten without ``--force``.

- ``check_file(path, inputs, flag, force)``: a file to write (``--json``, ``simulate --out``).
- ``check_dir(path, inputs, flag, force, owner)``: a folder of results (``--out``); created if missing.
- ``RunLock(dir)``: a lock file (pid, host) while a run owns a folder; a lock whose process is gone is
  stale and taken over, with a note.
- ``safe_name(name)``: a ``[problem] name`` as one folder name inside ``out/`` (no ``/``, ``..``, empty).

Every refusal is a TunerInputError naming the path, the flag and the fix. The probe that tests
writability uses the same temporary-name pattern as ``io.atomic``, so a name that is too long for
the filesystem is found here and not after the computing.
"""
from __future__ import annotations

import errno
import json
import os
import re
import secrets
import socket
import sys
from pathlib import Path

from ..errors import TunerInputError

LOCK_NAME = ".tuner.lock"
OWNER_NAME = ".tuner-owner.json"
FINISHED_NAME = "result.json"


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return Path(os.path.realpath(a)) == Path(os.path.realpath(b))


def refuse_inputs(path, inputs, flag: str) -> None:
    """An output that is (or, for a folder, contains) one of ``inputs`` is refused."""
    path = Path(path)
    for inp in inputs or ():
        inp = Path(inp)
        if not inp.exists():
            continue
        if path.exists() and _same_file(path, inp):
            raise TunerInputError(f"is also an input ({inp}); writing it would destroy the input", source=str(path),
                                  where=flag, fix=f"give {flag} a new file name")


def _oserror(path, flag: str, exc: OSError, fix: str | None = None):
    reason = exc.strerror or str(exc)
    if exc.errno == errno.ENAMETOOLONG:
        fix = fix or "use a shorter file or folder name"
    elif exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        fix = fix or f"choose a writable place for {flag}, or make it writable"
    elif exc.errno == errno.ENOSPC:
        fix = fix or "free disk space or write to another disk"
    return TunerInputError(f"cannot be written: {reason}", source=str(path), where=flag,
                           fix=fix or f"choose another path for {flag}")


def _probe(directory: Path, name: str, flag: str, shown) -> None:
    """Create and delete a file named as atomic_path's temporary for ``name`` in ``directory``."""
    probe = directory / f".{name}.tmp-{secrets.token_hex(4)}{Path(name).suffix}"
    try:
        fd = os.open(probe, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise _oserror(shown, flag, exc) from None


def input_files(paths, records=()) -> list:
    """Every file a run reads: ``paths`` (None skipped) and each recording's source file (a recording
    made in memory has none), for the ``inputs`` of ``check_file`` and ``check_dir``."""
    return [Path(p) for p in paths if p] + [Path(r.source) for r in records if r.source and r.source != "<memory>"]


def _guarded(check):
    """OS errors while judging a path (a name too long even to look at) become the flag's refusal."""
    import functools

    @functools.wraps(check)
    def judged(path, *args, flag: str = "--out", **kw):
        try:
            return check(path, *args, flag=flag, **kw)
        except OSError as exc:
            raise _oserror(path, flag, exc) from None
    return judged


@_guarded
def check_file(path, *, inputs=(), flag: str, force: bool = False) -> Path:
    """Judge a file output before computing; returns the path."""
    path = Path(path)
    refuse_inputs(path, inputs, flag)
    if path.is_dir():
        raise TunerInputError("is a folder, not a file", source=str(path), where=flag,
                              fix=f"give {flag} a file name, e.g. {path / 'report.json'}")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise TunerInputError(f"its folder {parent} does not exist", source=str(path), where=flag,
                              fix=f"create it first (mkdir -p {parent}) or write elsewhere")
    if not parent.is_dir():
        raise TunerInputError(f"{parent} is a file, not a folder", source=str(path), where=flag,
                              fix=f"give {flag} a path inside a folder")
    if path.exists() and not force:
        raise TunerInputError("exists already; tuner does not overwrite results unasked", source=str(path),
                              where=flag, fix="add --force to replace it, or give another file name")
    _probe(parent, path.name, flag, path)
    return path


def _make_dir(path: Path, flag: str) -> None:
    for part in [path, *path.parents]:
        if part.exists() and not part.is_dir():
            raise TunerInputError(f"{part} is a file, not a folder", source=str(path), where=flag,
                                  fix=f"give {flag} a folder path, or move that file")
        if part.exists():
            break
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _oserror(path, flag, exc) from None


@_guarded
def check_dir(path, *, inputs=(), flag: str = "--out", force: bool = False, owner: str | None = None,
              finished: str = FINISHED_NAME, resumable: bool = False, names=(FINISHED_NAME,)) -> Path:
    """Judge (and create) a result folder before computing.

    ``owner``: who the folder's results belong to (e.g. the problem file); a folder written by
    another owner is refused without ``force``. A folder with a finished result (``finished``) is
    refused without ``force`` unless ``resumable`` (a resume of the same run, checked by its
    checkpoint's fingerprint). ``names``: files the run will write, probed for writability.
    """
    path = Path(path)
    for inp in inputs or ():
        if Path(inp).exists() and path.exists() and _same_file(path, Path(inp)):
            raise TunerInputError(f"is also an input ({inp})", source=str(path), where=flag,
                                  fix=f"give {flag} a new folder")
    _make_dir(path, flag)
    for name in names:
        refuse_inputs(path / name, inputs, flag)
        _probe(path, name, flag, path / name)
    recorded = _read_owner(path)
    if owner is not None and recorded is not None and recorded != owner and not force:
        raise TunerInputError(f"holds the results of another problem ({recorded})", source=str(path), where=flag,
                              fix="give this run its own --out folder (or a different [problem] name), or add "
                                  "--force to replace them")
    if (path / finished).exists() and not force and not resumable:
        raise TunerInputError(f"holds a finished result ({path / finished})", source=str(path), where=flag,
                              fix="add --force to replace it, or give another --out folder")
    return path


def _read_owner(path: Path):
    try:
        return json.loads((path / OWNER_NAME).read_text()).get("owner")
    except (OSError, ValueError, AttributeError):
        return None


def write_owner(path, owner: str) -> None:
    from .atomic import atomic_write_text
    atomic_write_text(Path(path) / OWNER_NAME, json.dumps({"owner": owner}))


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    return True


class RunLock:
    """``with RunLock(dir):`` a run owns ``dir``; a second run into it is refused while the first lives."""

    def __init__(self, directory, flag: str = "--out"):
        self.path = Path(directory) / LOCK_NAME
        self.flag = flag
        self.note = None

    def _create(self) -> bool:
        # The lock appears with its owner already in it: written to a private file first, then linked
        # into place (atomic, and it fails if the lock exists). Created empty and filled after, a
        # second run could read it in between, find no owner, take it for stale and remove it.
        tmp = self.path.with_name(f"{LOCK_NAME}.{os.getpid()}.tmp")
        try:
            tmp.write_text(json.dumps({"pid": os.getpid(), "host": socket.gethostname()}))
            os.link(tmp, self.path)
        except FileExistsError:
            return False
        except OSError as exc:
            raise _oserror(self.path.parent, self.flag, exc) from None
        finally:
            tmp.unlink(missing_ok=True)
        return True

    def __enter__(self):
        for _ in range(3):
            if self._create():
                return self
            try:
                info = json.loads(self.path.read_text())
                pid, host = int(info["pid"]), str(info["host"])
            except (OSError, ValueError, KeyError, TypeError):
                pid, host = None, None
            if pid is not None and host == socket.gethostname() and pid != os.getpid() and _alive(pid):
                raise TunerInputError(f"is in use by another tuner run (pid {pid}, lock {self.path})",
                                      source=str(self.path.parent), where=self.flag,
                                      fix="wait for that run to finish, or give this run another --out folder")
            if pid is not None and host != socket.gethostname():
                raise TunerInputError(f"is in use by a tuner run on host {host} (pid {pid})",
                                      source=str(self.path.parent), where=self.flag,
                                      fix=f"wait for it, or remove {self.path} if that run is gone")
            self.note = f"took over a stale lock {self.path} (pid {pid} is gone)"
            try:
                self.path.unlink()
            except FileNotFoundError:
                pass
        raise TunerInputError(f"could not take the lock {self.path}", source=str(self.path.parent),
                              where=self.flag, fix="retry, or give another --out folder")

    def __exit__(self, *exc):
        try:
            if json.loads(self.path.read_text()).get("pid") == os.getpid():
                self.path.unlink()
        except (OSError, ValueError):
            pass
        return False


_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]+")


def safe_name(name, *, fallback: str = "problem", stream=None) -> str:
    """``name`` as a single folder name: other characters become '_', no leading dots, at most 100
    characters; says on ``stream`` (default stderr) what it became when it changed."""
    text = str(name) if name is not None else ""
    safe = re.sub(r"_+", "_", re.sub(r"\.\.+", "_", _UNSAFE.sub("_", text))).strip("._")[:100] or fallback
    if safe != text:
        (stream or sys.stderr).write(f"tuner: [problem] name {text!r} is not a plain folder name; "
                                     f"writing into {safe!r}\n")
    return safe
