"""Generated modules: Python source written to a cache directory, keyed by its hash, and imported.

numba compiles functions from source files and caches the machine code next to them
(``cache=True``), keyed by the file; it cannot cache code made with ``exec`` and does not
notice that a function it inlined changed. Code that depends on run-time data (the
friction-law registry's dispatch, :func:`judderlab.friction.registry.dispatch_source`;
later whole kernels per network topology) is therefore written as a module file whose
name holds the hash of its text: the same text gives the same file (numba's cache
stays valid across runs), other text gives another file.

The directory is ``$JUDDERLAB_CACHE_DIR``, else ``$XDG_CACHE_HOME/judderlab`` or
``~/.cache/judderlab``, with a ``generated/`` folder; if that cannot be written, a
private per-user folder in the system's temporary directory (see :func:`cache_dir`).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

__all__ = ["as_inline", "cache_dir", "instantiate", "load_generated", "module_name", "numba_cache_folder"]

_LOCK = threading.RLock()


def cache_dir() -> Path:
    """The folder generated modules are written to (created if missing).

    ``$JUDDERLAB_CACHE_DIR`` when set (an error if it cannot be written: a folder the user
    named is not replaced silently), else ``$XDG_CACHE_HOME/judderlab`` or
    ``~/.cache/judderlab``; if that cannot be written, a folder of this user's own in the
    system's temporary directory (mode 0700, owned by the user: code is imported from
    there, so a folder another user could write is never used), else a fresh private one.
    """
    env = os.environ.get("JUDDERLAB_CACHE_DIR")
    if env:
        folder = Path(env) / "generated"
        problem = _writable(folder)
        if problem:
            from judderlab.errors import OutputError

            raise OutputError(f"cannot write generated kernels there ({problem}); set it to a writable folder",
                              file=env, field="JUDDERLAB_CACHE_DIR")
        return folder
    xdg = os.environ.get("XDG_CACHE_HOME")
    folder = (Path(xdg) if xdg else Path.home() / ".cache") / "judderlab" / "generated"
    if not _writable(folder):
        return folder
    private = Path(tempfile.gettempdir()) / f"judderlab-{os.getuid() if hasattr(os, 'getuid') else 'user'}"
    if _private(private) and not _writable(private / "generated"):
        return private / "generated"
    return Path(tempfile.mkdtemp(prefix="judderlab-generated-"))  # 0700, this process's own


def numba_cache_folder(folder: Path) -> Path:
    """Where numba keeps the machine code of the modules in ``folder``: with
    ``$NUMBA_CACHE_DIR`` set, its subfolder for ``folder`` (numba's user-provided cache
    locator, named as numba names it), else ``folder/__pycache__``. (A check for a
    compiled kernel that looked only in ``__pycache__`` never found one under
    ``$NUMBA_CACHE_DIR``, a usual setting in containers: ``launch-mc`` then stayed on the
    generic kernel, 3-4x slower, below 15,000 launches.)"""
    from numba.core import config

    if not config.CACHE_DIR:
        return folder / "__pycache__"
    try:
        from numba.core.caching import _CacheLocator

        return Path(config.CACHE_DIR) / _CacheLocator.get_suitable_cache_subpath(str(folder / "module.py"))
    except (ImportError, AttributeError):  # pragma: no cover - numba's internals changed
        return folder / "__pycache__"


def _writable(folder: Path) -> str:
    """'' when ``folder`` exists (made if missing) and a file can be written in it, else why not."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".probe-")
        os.close(fd)
        os.unlink(probe)
        return ""
    except OSError as exc:
        return exc.strerror or str(exc)


def _private(folder: Path) -> bool:
    """``folder`` is (or is made) a real folder of this user's that nobody else can write."""
    import stat

    try:
        folder.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(folder)
    except OSError:
        return False
    if not stat.S_ISDIR(st.st_mode) or st.st_mode & 0o022:
        return False
    return not hasattr(os, "getuid") or st.st_uid == os.getuid()


def module_name(stem: str, source: str) -> str:
    """The name (and file stem) :func:`load_generated` gives ``source``: ``_jlgen_<stem>_<hash>``."""
    return f"_jlgen_{stem}_{hashlib.sha256(source.encode('utf-8')).hexdigest()[:20]}"


def load_generated(stem: str, source: str):
    """Import ``source`` as the module ``_jlgen_<stem>_<hash>`` from a file of that name in
    :func:`cache_dir` (written atomically if absent); the same module object on later calls.

    A file found is marked as used (:func:`_mark_used`, so pruning keeps the ones in use);
    one that another process prunes between finding and importing it is written again."""
    name = module_name(stem, source)
    with _LOCK:
        module = sys.modules.get(name)
        if module is not None:
            return module
        import judderlab._numba_load  # noqa: F401  (its kernels load without numba's compiler set-up)

        path = cache_dir() / f"{name}.py"
        for attempt in (1, 2):
            _ensure(path, name, stem, source)
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            try:
                spec.loader.exec_module(module)
            except FileNotFoundError:
                sys.modules.pop(name, None)
                if attempt == 2:
                    raise
                continue
            except BaseException:
                sys.modules.pop(name, None)
                raise
            return module


def _ensure(path: Path, name: str, stem: str, source: str) -> None:
    """``path`` holds ``source``: touched if it does, written atomically if not."""
    try:
        if path.is_file() and path.read_text(encoding="utf-8") == source:
            _mark_used(path)
            return
    except OSError:
        pass
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(source)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    _prune(path.parent, stem)


#: Generated files kept per stem (the most recently used); older ones go, with numba's
#: caches of them, once they are a week unused (a run still using one reads it from memory).
KEEP, MAX_AGE = 8, 7 * 86400.0


def _used_marker(path: Path) -> Path:
    return path.with_name(path.stem + ".used")


def _mark_used(path: Path) -> None:
    """Record that the generated module ``path`` is in use: the time of a marker file beside
    it, at most once a day. Not the module's own time: numba's cache of the module is keyed
    by the file's modification time, so touching the module made the next run compile its
    kernels again (one to a few minutes: every 3.5 days when that was done)."""
    marker = _used_marker(path)
    try:
        if time.time() - marker.stat().st_mtime < 86400.0:
            return
    except OSError:
        pass
    try:
        marker.touch()
    except OSError:
        pass  # a read-only cache folder: the module is still used, pruning may take it later


def _last_used(path: Path) -> float:
    """When ``path`` was written or last marked as used (:func:`_mark_used`)."""
    try:
        marked = _used_marker(path).stat().st_mtime
    except OSError:
        marked = 0.0
    return max(path.stat().st_mtime, marked)


def _prune(folder: Path, stem: str) -> None:
    files = sorted(folder.glob(f"_jlgen_{stem}_*.py"), key=_last_used, reverse=True)
    now = time.time()
    for old in files[KEEP:]:
        try:
            if now - _last_used(old) < MAX_AGE:
                continue
            for cached in numba_cache_folder(folder).glob(f"{old.stem}.*"):
                cached.unlink(missing_ok=True)
            old.unlink(missing_ok=True)
            _used_marker(old).unlink(missing_ok=True)
        except OSError:
            pass


def instantiate(template: str, *, key: str):
    """The module ``template`` (a dotted name) generated again for ``key``: its own source
    text with a header naming ``key`` (e.g. the law dispatch it is compiled with), loaded
    with :func:`load_generated`. Its module-level code runs again in the new module.

    A template whose kernels call those of other modules names them in a line
    ``_CODEGEN_USES = ("package.module", ...)``; a digest of their sources (and of the
    modules they name so in turn) goes into the header: numba's disk cache of the
    generated module does not see a change to a function it calls, its name then does."""
    text = _source(template)
    header = f"# Generated by judderlab._codegen.instantiate from {template} for {key}; do not edit.\n"
    uses = _uses_digest(text)
    if uses:
        header += f"# Calls modules of digest {uses}.\n"
    return load_generated(template.rsplit(".", 1)[-1].lstrip("_"), header + text)


def _source(module: str) -> str:
    """The source text of the module ``module`` (a dotted name), found without importing it."""
    spec = importlib.util.find_spec(module)
    if spec is None or not spec.origin:
        raise ImportError(f"no source for {module}")
    return Path(spec.origin).read_text(encoding="utf-8")


def _uses_digest(text: str, _path: tuple = ()) -> str:
    """Digest of the sources of the modules ``text`` names in ``_CODEGEN_USES``, with theirs ('' if none);
    ``_path``: the modules naming this one (a cycle is an ImportError, not a RecursionError)."""
    import re

    found = re.search(r"^_CODEGEN_USES = \(([^)]*)\)", text, re.MULTILINE)
    if not found:
        if re.search(r"^_CODEGEN_USES\b", text, re.MULTILINE):  # read otherwise, the digest would be left out
            raise ImportError("_CODEGEN_USES must be written as a tuple of module names in quotes: "
                              "_CODEGEN_USES = (\"package.module\", ...)")
        return ""
    digest = hashlib.sha256()
    for name in re.findall(r"[\"']([\w.]+)[\"']", found.group(1)):  # the quoted names (not a comment's words)
        if name in _path:
            raise ImportError(f"_CODEGEN_USES names {name} again below itself: {' -> '.join(_path + (name,))}")
        used = _source(name)
        digest.update(f"{name}\n{_uses_digest(used, _path + (name,))}\n{used}".encode("utf-8"))
    return digest.hexdigest()[:16]


def as_inline(fn):
    """``fn`` (a plain function or a numba ``@njit`` one) as an ``@njit(inline="always")``
    function, so that a caller compiles it in place."""
    from numba import njit

    return njit(nogil=True, inline="always")(getattr(fn, "py_func", fn))
