"""Writing outputs so that a failed run never leaves a partial or mixed folder.

Every output folder is written whole: the run builds the complete folder in a
private staging directory beside the destination (``.NAME.staging-*``) and
swaps it in with renames only after the whole run succeeded
(:func:`staged_output` for a new folder, :func:`updated_folder` for
``check``/``simulate``, which start from a copy of the existing folder, file
modes kept).  So:

* the old folder survives any failure, untouched;
* no file of an earlier run remains beside the new ones (a re-plan drops the
  earlier ``simulation.yaml``, ``certification.yaml`` and figures);
* a lock file ``.NAME.lock`` (``flock``) refuses a second run into the same
  folder while one is writing (exit 2);
* SIGTERM and SIGHUP end the run through the same clean-up (exit 128 + signal);
* an unwritable destination is a one-line error (exit 2), never a traceback;
* an existing folder holding files chamferless does not write (a spec, a
  sub-folder) is never replaced: the run is refused.

:func:`dump_yaml` refuses to write a NaN or an infinity, naming the key path.
"""

from __future__ import annotations

import ctypes
import enum
import errno
import glob
import math
import os
import re
import shutil
import signal
import stat
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import yaml

from contacts.errors import InputError

try:  # fcntl is POSIX; without it runs are not locked against each other
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None  # type: ignore[assignment]


class NonFiniteError(InputError):
    """A result to be written holds NaN or an infinity (always caused by the input)."""


class Terminated(SystemExit):
    """SIGTERM or SIGHUP arrived while an output folder was being staged."""

    def __init__(self, signum: int) -> None:
        super().__init__(128 + signum)
        self.signum = signum


class _Dumper(yaml.SafeDumper):
    pass


def _float_repr(dumper: yaml.SafeDumper, value: float):
    # Fixed precision keeps reports byte-identical across runs and platforms.
    text = f"{value:.10g}"
    if "." not in text and "e" not in text:
        text += ".0"
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(float, _float_repr)
# statuses and kinds are StrEnums in the code and plain strings in every file
_Dumper.add_multi_representer(enum.Enum, lambda dumper, v: dumper.represent_data(v.value))


class _SpecFloat(float):
    """A number the user wrote in a spec: echoed as written (shortest round-trip repr), not
    at the 10 digits of computed numbers, so that a report's spec echo equals the file."""


def _spec_float_repr(dumper: yaml.SafeDumper, value: float):
    text = repr(float(value))
    mantissa, e, exponent = text.partition("e")
    if "." not in mantissa:  # 1e-05 -> 1.0e-05: a float to every YAML reader, not a string
        mantissa += ".0"
    text = mantissa + e + exponent
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(_SpecFloat, _spec_float_repr)


def _exact_numbers(x):
    if isinstance(x, dict):
        return {k: _exact_numbers(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_exact_numbers(v) for v in x]
    if type(x) is float:
        return _SpecFloat(x)
    return x


def non_finite_path(data: object, root: str = "") -> tuple[str, float] | None:
    """The key path and value of the first NaN or infinity in ``data`` (None if none).
    Iterative, so that depth is no concern."""
    todo: list[tuple[str, object]] = [(root, data)]
    while todo:
        path, v = todo.pop()
        if isinstance(v, float):
            if not math.isfinite(v):
                return path or "(top)", v
        elif isinstance(v, dict):
            for k, x in reversed(list(v.items())):
                todo.append((f"{path}.{k}" if path else str(k), x))
        elif isinstance(v, (list, tuple)):
            for i in range(len(v) - 1, -1, -1):
                todo.append((f"{path}[{i}]", v[i]))
        elif hasattr(v, "dtype") and hasattr(v, "tolist"):  # numpy scalar or array
            todo.append((path, v.tolist()))
    return None


def check_finite(data: object, what: str = "report") -> None:
    bad = non_finite_path(data)
    if bad is not None:
        path, value = bad
        raise NonFiniteError(f"{what}.{path}", value,
                             "the result is not a finite number, so nothing was written (the "
                             "input makes it degenerate: check the spec's sizes, forces and options)")


def dump_yaml(data: object, what: str = "report") -> str:
    """Deterministic YAML (sorted keys off: insertion order is the report's order).  Numbers
    have 10 significant digits, except in a top-level ``spec`` (the user's own spec echoed),
    which are written as read.  Raises :class:`NonFiniteError` naming the key path of a NaN or an infinity."""
    check_finite(data, what)
    if isinstance(data, dict) and isinstance(data.get("spec"), dict):
        # the spec echo holds the user's numbers: written exactly as read
        data = {**data, "spec": _exact_numbers(data["spec"])}
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)


def dump_report(data: dict) -> str:
    """report.yaml's text: :func:`dump_yaml` of ``data`` (less any mark it was read with)
    with the integrity mark as its last line (:mod:`planner.integrity`)."""
    from planner.integrity import KEY, marked

    return marked(dump_yaml({k: v for k, v in data.items() if k != KEY}))


# --------------------------------------------------------------------------- folders
# What chamferless writes into an output folder; a folder holding anything else
# (a spec, notes, a sub-folder) is not replaced.
_OUTPUT_FILE = re.compile(r"(report|certification|simulation|refinement|study)\.(yaml|md)\Z"
                          r"|[A-Za-z0-9_.-]+\.png\Z")


def out_path(out_dir: str | Path, option: str = "--out") -> Path:
    """Validate an output-folder argument: not empty, not a file, not a root."""
    text = str(out_dir)
    if text.strip() == "":
        raise InputError(option, text, "must name a folder (an empty path would write into the "
                         "current directory)")
    if "\x00" in text:
        raise InputError(option, text, "must not contain a NUL character")
    out = Path(os.path.abspath(text))
    if out.parent == out:
        raise InputError(option, text, "must not be a filesystem root")
    if out.is_symlink():
        raise InputError(option, text, "is a symbolic link: give the folder it points to (an "
                         "output folder is replaced whole)")
    if out.exists() and not out.is_dir():
        raise InputError(option, text, "exists and is not a directory")
    return out


def replaceable_out(out_dir: str | Path, option: str = "--out") -> Path:
    """:func:`out_path`, and the folder holds only files chamferless writes (it will be
    replaced whole): checked before a long run, not only when its output is written."""
    out = out_path(out_dir, option)
    _replaceable(out, option)
    return out


def _replaceable(out: Path, option: str) -> None:
    if not out.is_dir():
        return
    try:
        names = sorted(os.listdir(out))
    except OSError as exc:
        raise InputError(option, str(out), f"cannot be read ({_why(exc)})") from None
    for n in names:
        p = out / n
        if p.is_symlink() or not p.is_file() or not _OUTPUT_FILE.match(n):
            raise InputError(option, str(out), f"holds {n!r}, which chamferless did not write: "
                             "choose a new or empty folder (an output folder is replaced whole)")


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


@contextmanager
def _lock(parent: Path, name: str, option: str) -> Iterator[None]:
    if fcntl is None:  # pragma: no cover
        yield
        return
    path = parent / f".{name}.lock"
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise InputError(option, str(parent / name), f"cannot be written ({_why(exc)})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise InputError(option, str(parent / name),
                             "another chamferless run is writing into this folder") from None
        try:  # the lock file may have been removed by its previous holder meanwhile
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        yield
    finally:
        try:
            os.unlink(path)
        except OSError:
            pass
        os.close(fd)


@contextmanager
def _terminate_cleanly() -> Iterator[None]:
    """SIGTERM/SIGHUP raise :class:`Terminated` in this process (so ``finally`` clean-ups
    run); forked workers keep the default action."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    owner = os.getpid()

    def handler(signum, frame):
        if os.getpid() != owner:
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)
            return
        raise Terminated(signum)

    sigs = [s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None)) if s]
    old = {s: signal.signal(s, handler) for s in sigs}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2); False where unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    rc = fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _swap_in(stage: Path, out: Path) -> None:
    """Put the finished ``stage`` at ``out``; the previous ``out`` (if any) ends up at
    ``stage``'s path, to be removed by the caller."""
    mask = {signal.SIGTERM, signal.SIGHUP, signal.SIGINT} if hasattr(signal, "pthread_sigmask") \
        else set()
    if mask:
        old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, mask)
    try:
        if not out.exists():
            os.rename(stage, out)
            stage.mkdir()  # so that the caller's removal finds something
            return
        if _exchange(stage, out):
            return
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        os.rmdir(old)
        os.rename(out, old)
        try:
            os.rename(stage, out)
        except OSError:
            os.rename(old, out)
            raise
        os.rename(old, stage)
    finally:
        if mask:
            signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)


def _default_dir_mode() -> int:
    um = os.umask(0)
    os.umask(um)
    return 0o777 & ~um


def reclaim_staging(parent: Path, name: str) -> list[str]:
    """Remove the staging folders ``.NAME.staging-*`` a killed run (SIGKILL, power loss) left
    beside ``NAME``; call it holding the folder's lock, so that no live run owns them.  Left
    alone while a ``.NAME.old-*`` exists: a run killed between its two renames may have the
    only complete copy in either.  The names removed."""
    if any(parent.glob(f".{glob.escape(name)}.old-*")):
        return []
    gone = []
    for st in parent.glob(f".{glob.escape(name)}.staging-*"):
        if st.is_dir() and not st.is_symlink():
            shutil.rmtree(st, ignore_errors=True)
            gone.append(st.name)
    return gone


@contextmanager
def _staging(out_dir: str | Path, option: str, copy_existing: bool) -> Iterator[Path]:
    if copy_existing:  # an existing report folder, possibly reached through a link
        out_dir = os.path.realpath(out_dir)
    out = out_path(out_dir, option)
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(option, str(out_dir), f"cannot be created ({_why(exc)})") from None
    if not copy_existing:
        _replaceable(out, option)
    with _terminate_cleanly(), _lock(parent, out.name, option):
        reclaim_staging(parent, out.name)
        try:
            stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-", dir=parent))
        except OSError as exc:
            raise InputError(option, str(out_dir), f"cannot be written ({_why(exc)})") from None
        try:
            if out.is_dir():
                os.chmod(stage, stat.S_IMODE(out.stat().st_mode))
            else:
                os.chmod(stage, _default_dir_mode())
            if copy_existing:
                for item in sorted(out.iterdir()):
                    if item.is_symlink():
                        os.symlink(os.readlink(item), stage / item.name)
                    elif item.is_dir():
                        shutil.copytree(item, stage / item.name, symlinks=True)
                    else:
                        shutil.copy2(item, stage / item.name)
            yield stage
            try:
                _swap_in(stage, out)
            except OSError as exc:
                raise InputError(option, str(out_dir), f"cannot be replaced ({_why(exc)}); "
                                 "the previous folder is unchanged") from None
        except OSError as exc:
            raise InputError(option, str(out_dir), f"cannot be written ({_why(exc)}); "
                             "the previous folder is unchanged") from None
        finally:
            shutil.rmtree(stage, ignore_errors=True)


@contextmanager
def staged_output(out_dir: str | Path, option: str = "--out") -> Iterator[Path]:
    """Yield an empty staging directory; on success it replaces ``out_dir`` whole.

    On any exception (or SIGTERM/SIGHUP) the staging directory is removed and
    ``out_dir`` is left exactly as it was (created only if the run succeeded).
    """
    with _staging(out_dir, option, copy_existing=False) as stage:
        yield stage


@contextmanager
def updated_folder(folder: str | Path, option: str = "REPORT") -> Iterator[Path]:
    """Yield a staging copy of the existing ``folder`` (files and their modes); on success
    the copy, with whatever the caller changed in it, replaces ``folder`` whole."""
    with _staging(folder, option, copy_existing=True) as stage:
        yield stage


def write_file_atomically(path: Path, writer) -> None:
    """``writer(tmp)`` writes a sibling temporary file, which then replaces ``path`` in one
    rename: a reader sees the old file or the new one, never a part (the temporary file is
    removed whatever happens)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp{path.suffix}")
    try:
        writer(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
