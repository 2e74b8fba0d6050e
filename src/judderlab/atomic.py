"""The one output helper: every file and run folder judderlab writes goes through here.

Files are written to a temporary file beside the target and renamed over it, so a reader
never sees a half-written file and an interrupted run leaves the previous file (or none).
Run folders (``bench --out DIR``, ``programme --out DIR``, ...) are built in a temporary
folder beside ``DIR`` and committed as a whole (:func:`output_directory`): a folder is a
complete run or absent, never two runs mixed. Files that make one output beside each other
(``identify``'s material file, per-engagement tables and plot) are written as one
(:func:`write_files_atomic`): all of them, or none and every target as it was.

The rules, the same for every writer:

* only a regular file (or a symbolic link to one, written through) is ever replaced; a
  device node, FIFO, socket, directory, dangling link or link loop as the target is
  refused (:class:`~judderlab.errors.OutputError`, exit status 2) before anything is
  written. A rename over ``/dev/null`` would replace the device with a file.
* an existing target is replaced only with ``overwrite=True`` (the CLI's ``--overwrite``);
* every failure (an exception, a full disk, a read-only folder) removes the temporary
  file or folder; the error of the operating system becomes an :class:`OutputError`;
* temporary files are named ``.NAME.PID-XXXXXXXX.tmp`` (folders ``.NAME.PID-XXXXXXXX.tmpdir``);
  those a killed run left behind (their process is gone) are removed by the next write
  of the same target.

Written files get the usual permissions (0666 less the umask), not the private 0600 of
a temporary file.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import stat
import tempfile
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path

from judderlab.errors import JudderlabWarning, OutputError
from judderlab.inputfile import _kind  # what a non-regular file is, in words (one table for readers and writers)

__all__ = ["check_output_target", "output_directory", "write_atomic", "write_files_atomic", "write_text_atomic",
           "os_error_text"]

#: Files whose presence marks a folder as a judderlab output folder (replaceable with
#: ``overwrite``); a folder holding none of them is never replaced.
RUN_MARKERS: tuple[str, ...] = ("run.json", "report.html", "map.json", "pca.json", "bench_cases.json",
                                "launches.json", "chunks")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def os_error_text(exc: OSError) -> str:
    """A short reason for an operating-system error, without a traceback.

    ``[Errno 28] No space left on device`` becomes ``no space left on device``;
    ``EROFS`` / ``EACCES`` say the folder is read-only or not writable.
    """
    code = getattr(exc, "errno", None)
    if code == errno.ENOSPC:
        return "no space left on device"
    if code == errno.EDQUOT:
        return "disk quota exceeded"
    if code == errno.EROFS:
        return "read-only file system"
    if code in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if code == errno.ELOOP:
        return "a symbolic link loop"
    return (exc.strerror or str(exc)).lower() if (exc.strerror or str(exc)) else type(exc).__name__


def check_output_target(path, *, overwrite: bool = True, field: str | None = "--out") -> Path:
    """The path a file output will really be written to, after the checks of every writer.

    Parameters
    ----------
    path : str or path
        The output file.
    overwrite : bool
        Whether an existing regular file may be replaced.
    field : str, optional
        The option named in the error (``--out``).

    Returns
    -------
    Path
        ``path``, or the regular file a symbolic link ``path`` points to (written through).

    Raises
    ------
    OutputError
        ``path`` is (or links to) a directory, device, FIFO or socket; a dangling link or a
        link loop; or exists and ``overwrite`` is false.
    """
    path = Path(path)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return path
    except OSError as exc:
        raise OutputError(f"cannot be used as an output: {os_error_text(exc)}", file=path, field=field) from None
    if stat.S_ISLNK(st.st_mode):
        try:
            target = Path(os.path.realpath(path, strict=True))
            st = os.stat(target)
        except OSError as exc:
            if getattr(exc, "errno", None) == errno.ELOOP:
                raise OutputError("is a symbolic link loop; not writing", file=path, field=field) from None
            raise OutputError("is a dangling symbolic link; not writing through it", file=path,
                              field=field) from None
        if not stat.S_ISREG(st.st_mode):
            raise OutputError(f"is a symbolic link to {_kind(st.st_mode)} ({target}); judderlab writes only "
                              "regular files", file=path, field=field)
        path = target
    elif not stat.S_ISREG(st.st_mode):
        raise OutputError(f"is {_kind(st.st_mode)}; judderlab writes only regular files", file=path, field=field)
    if not overwrite:
        raise OutputError("exists; pass --overwrite to replace it", file=path, field=field)
    return path


_TEMP = re.compile(r"\.(?P<name>.+)\.(?:(?P<pid>\d+)-)?[A-Za-z0-9_]{6,}\.tmp(?:dir)?")
_STALE_AGE_S = 24 * 3600.0  # an old-style temporary (no pid in the name) older than this is stale


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True
    return True


def _clean_stale(folder: Path, name: str, dead: Iterable[int] = ()) -> None:
    """Remove the temporaries of ``folder/name`` that a killed run left behind: those of a
    process no longer alive, and of the processes ``dead`` (killed, maybe not yet reaped)."""
    dead = {int(pid) for pid in dead}
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    import time

    for entry in entries:
        m = _TEMP.fullmatch(entry.name)
        if m is None or m["name"] != name:
            continue
        try:
            if m["pid"] is not None:
                stale = int(m["pid"]) in dead or not _pid_alive(int(m["pid"]))
            else:
                stale = time.time() - entry.stat(follow_symlinks=False).st_mtime > _STALE_AGE_S
            if not stale:
                continue
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path, ignore_errors=True)
            else:
                os.unlink(entry.path)
        except OSError:
            pass


def _temporary_beside(target: Path) -> str:
    """An empty temporary file beside ``target``, named as :func:`_clean_stale` recognises
    (``.<name>.<pid>-<random>.tmp``)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.{os.getpid()}-", suffix=".tmp", dir=target.parent)
    os.close(fd)
    return tmp


def _mkdir(folder: Path, field: str | None) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError("exists and is not a directory", file=folder, field=field) from None
    except OSError as exc:
        raise OutputError(f"could not be created: {os_error_text(exc)}", file=folder, field=field) from None


def write_atomic(path, write: Callable[[str], None], *, overwrite: bool = True, field: str | None = "--out") -> Path:
    """Call ``write(temporary_path)`` and move the result to ``path`` atomically.

    Parameters
    ----------
    path : str or path
        The target file.
    write : callable
        Writes the whole content to the temporary path it is given.
    overwrite : bool
        Whether an existing regular file ``path`` may be replaced (the library default;
        commands pass their ``--overwrite``).
    field : str, optional
        The option named in errors.

    Returns
    -------
    Path
        The file written (the link's target when ``path`` is a link to a regular file).

    Raises
    ------
    OutputError
        A target that is not a regular file, an existing one without ``overwrite``, or an
        operating-system failure (full disk, read-only folder); nothing is left behind.
    """
    path = check_output_target(path, overwrite=overwrite, field=field)
    _mkdir(path.parent, field)
    _clean_stale(path.parent, path.name)
    try:
        tmp = _temporary_beside(path)
    except OSError as exc:
        raise OutputError(f"could not be written: {os_error_text(exc)}", file=path, field=field) from None
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        check_output_target(path, overwrite=True, field=field)  # not swapped for a device meanwhile
        os.replace(tmp, path)
    except OSError as exc:
        _unlink_quietly(tmp)
        raise OutputError(f"could not be written: {os_error_text(exc)}", file=path, field=field) from None
    except BaseException:
        _unlink_quietly(tmp)
        raise
    return path


def _unlink_quietly(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def write_text_atomic(path, text: str, *, overwrite: bool = True, field: str | None = "--out") -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (see :func:`write_atomic`)."""

    def write(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)

    return write_atomic(path, write, overwrite=overwrite, field=field)


def write_files_atomic(files: Sequence[tuple], *, overwrite: bool = True, field: str | None = "--out") -> list[Path]:
    """Write several files as one output: all of them, or none (every target as it was).

    The run folders' rule (:func:`output_directory`) for files beside each other (``identify``'s
    material file, per-engagement tables and plot): every target is checked first (the checks of
    :func:`write_atomic`), then every file is written to a temporary beside its target, and only
    when all are written are they renamed into place. A rename that fails puts back the files
    already replaced (each kept, as a hard link or copy, until the end) and removes the new ones.

    Parameters
    ----------
    files : sequence of (path, write)
        Each target and the callable that writes its whole content to the temporary path it
        is given (as :func:`write_atomic`'s ``write``); no target twice.
    overwrite, field
        As for :func:`write_atomic`.

    Returns
    -------
    list of Path
        The files written, in the order given (a link's target for a link to a regular file).

    Raises
    ------
    OutputError
        A target that is not a regular file, an existing one without ``overwrite``, a target
        given twice, or an operating-system failure; nothing is left behind and no target changed.
    """
    files = [(Path(path), write) for path, write in files]
    targets = [check_output_target(path, overwrite=overwrite, field=field) for path, _ in files]
    seen: dict = {}
    for (path, _), target in zip(files, targets):
        key = os.path.normcase(os.path.abspath(target))
        if key in seen:
            raise OutputError(f"is given twice (also as {seen[key]})", file=path, field=field)
        seen[key] = path
    temps: list[str] = []
    done: list[tuple[Path, str | None]] = []  # (target replaced, its previous content or None)
    current = files[0][0] if files else None
    try:
        for (path, write), target in zip(files, targets):
            current = path
            _mkdir(target.parent, field)
            _clean_stale(target.parent, target.name)
            tmp = _temporary_beside(target)
            temps.append(tmp)
            write(tmp)
            os.chmod(tmp, 0o666 & ~_umask())
        for (path, _), target, tmp in zip(files, targets, temps):
            current = path
            check_output_target(path, overwrite=overwrite, field=field)  # not swapped for a device meanwhile
            backup = _keep_copy(target) if os.path.lexists(target) else None
            try:
                os.replace(tmp, target)
            except BaseException:
                if backup is not None:
                    _unlink_quietly(backup)
                raise
            done.append((target, backup))
    except BaseException as exc:
        for target, backup in reversed(done):
            try:
                if backup is not None:
                    os.replace(backup, target)
                else:
                    os.unlink(target)
            except OSError as undo:  # the error raised stays the first; this target is not as it was
                warnings.warn(JudderlabWarning(
                    f"{target}: could not be put back after the failed write ({os_error_text(undo)}); "
                    + (f"its previous content is kept in {backup}" if backup is not None
                       else "it holds the new content, it did not exist before")), stacklevel=2)
        for tmp in temps:
            _unlink_quietly(tmp)
        if isinstance(exc, OSError):
            raise OutputError(f"could not be written: {os_error_text(exc)}", file=current, field=field) from None
        raise
    for _, backup in done:
        if backup is not None:
            _unlink_quietly(backup)
    return targets


def _keep_copy(target: Path) -> str:
    """A temporary beside ``target`` holding its present content (a hard link, else a copy)."""
    keep = _temporary_beside(target)
    os.unlink(keep)
    try:
        os.link(target, keep)
    except OSError:
        try:
            shutil.copy2(target, keep)
        except BaseException:
            _unlink_quietly(keep)  # a copy that failed half-way (a full disk) is not left behind
            raise
    return keep


def _is_inside(path: Path, folder: Path) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
        return True
    except (ValueError, OSError, RuntimeError):
        return False


def check_output_directory(out, *, overwrite: bool = False, inputs: Iterable = (), resumable: bool = False,
                           field: str | None = "--out") -> Path:
    """Check a run folder before any work: what :func:`output_directory` would refuse.

    Parameters
    ----------
    out : str or path
        The run folder.
    overwrite : bool
        Whether an existing judderlab output folder may be replaced.
    inputs : iterable of path
        The command's input files: none may lie inside ``out`` (the commit replaces it).
    resumable : bool
        The command resumes from ``out/chunks``: a folder holding only ``chunks`` (an
        interrupted run) is taken without ``overwrite``.
    field : str, optional
        The option named in errors.

    Raises
    ------
    OutputError
        ``out`` is a file, device or link to one; an input lies inside it; it exists with
        files and is not a judderlab output folder (none of :data:`RUN_MARKERS`); or it is
        a complete output folder and ``overwrite`` is false.
    """
    out = Path(out)
    try:
        st = os.lstat(out)
    except FileNotFoundError:
        return out
    except OSError as exc:
        raise OutputError(f"cannot be used as an output folder: {os_error_text(exc)}", file=out, field=field) from None
    if stat.S_ISLNK(st.st_mode):
        raise OutputError("is a symbolic link; give the folder itself", file=out, field=field)
    if not stat.S_ISDIR(st.st_mode):
        raise OutputError("exists and is not a directory", file=out, field=field)
    for p in inputs:
        if p is not None and (_is_inside(Path(p), out) or _same(Path(p), out)):
            raise OutputError(f"holds the input {p}; the output folder is replaced as a whole and "
                              "judderlab never overwrites an input", file=out, field=field)
    try:
        names = {e.name for e in os.scandir(out)}
    except OSError as exc:
        raise OutputError(f"cannot be listed: {os_error_text(exc)}", file=out, field=field) from None
    names = {n for n in names if not _TEMP.fullmatch(n)}
    if not names:
        return out
    if not names & set(RUN_MARKERS):
        raise OutputError("exists and is not a judderlab output folder (no run.json); judderlab replaces its "
                          "output folder as a whole, so give a new or empty folder", file=out, field=field)
    if resumable and names <= {"chunks"}:
        return out  # an interrupted run: resume
    if not overwrite:
        raise OutputError("exists; pass --overwrite to replace it", file=out, field=field)
    return out


def _same(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    rc = renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    if rc == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP if hasattr(errno, "ENOTSUP") else errno.EINVAL):
        return False
    raise OSError(code, os.strerror(code), str(b))


@contextlib.contextmanager
def output_directory(out, *, overwrite: bool = False, inputs: Iterable = (), keep: tuple[str, ...] = (),
                     resumable: bool = False, field: str | None = "--out") -> Iterator[Path]:
    """Build a run folder in a temporary folder beside ``out`` and commit it as a whole.

    Write every file of the run into the folder this yields; when the ``with`` block ends
    normally the folder replaces ``out`` (atomically where the system can swap two
    folders, otherwise by two renames); on any failure it is removed and ``out`` is as it
    was. The checks of :func:`check_output_directory` run first.

    Parameters
    ----------
    out : str or path
        The run folder.
    overwrite, inputs, resumable, field
        See :func:`check_output_directory`.
    keep : tuple of str
        Entries of an existing ``out`` carried into the new folder at the commit (the
        finished chunks a resumable run wrote there directly).

    Yields
    ------
    Path
        The temporary folder to write into.
    """
    out = Path(out)
    inputs = list(inputs)
    check_output_directory(out, overwrite=overwrite, inputs=inputs, resumable=resumable, field=field)
    parent = out.parent if str(out.parent) else Path(".")
    _mkdir(parent, field)
    _clean_stale(parent, out.name)
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.{os.getpid()}-", suffix=".tmpdir", dir=parent))
    except OSError as exc:
        raise OutputError(f"could not be created: {os_error_text(exc)}", file=out, field=field) from None
    try:
        yield staging
        os.chmod(staging, 0o777 & ~_umask())
        check_output_directory(out, overwrite=True, inputs=inputs, resumable=resumable, field=field)
        if out.is_dir():
            for name in keep:
                if (out / name).exists() and not (staging / name).exists():
                    os.rename(out / name, staging / name)
            if not _exchange(staging, out):
                old = Path(tempfile.mkdtemp(prefix=f".{out.name}.{os.getpid()}-", suffix=".tmpdir", dir=parent))
                os.rmdir(old)
                os.rename(out, old)
                os.rename(staging, out)
                staging = old
            shutil.rmtree(staging, ignore_errors=True)  # the previous run, now at the temporary name
        else:
            os.rename(staging, out)
    except OSError as exc:
        shutil.rmtree(staging, ignore_errors=True)
        raise OutputError(f"could not be written: {os_error_text(exc)}", file=out, field=field) from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
