"""Every console block of README.md and docs/*.md runs as written (issue 19, item 7).

A console block is a ```console fence; its commands are the lines starting with ``$ ``
(a line ending in ``\\`` continues on the next one); other lines are output and are not
checked. Each page's commands run in order, through bash, in a fresh temporary directory
that stands in for the repository's root: ``examples``, ``src``, ``benchmarks``, ``tests``
and ``pyproject.toml`` are symlinked into it, so ``examples/...`` and ``src/judderlab/...`` resolve and whatever a
command writes stays in the temporary directory. The venv's ``bin`` (the one running
pytest) is first on PATH, as after ``. .venv/bin/activate``, so ``judderlab`` and
``python`` are the venv's.

Exit status: a command must exit 0, unless its line says otherwise in a comment, in words
a reader understands: ``# exit status 1 (judder found)`` expects 1, ``# exit status 2``
expects 2 (bad input, to show the error). A line whose comment says
``(not run by the docs test: <reason>)`` is skipped; only the commands listed in
test_skips_are_rare_and_explained may say so (one needs a Dask scheduler on the network;
three run a test file of this suite, which ``make test`` runs anyway).

A python block is a ```python fence. After a page's commands, its python blocks run in
order, in the same temporary directory, as one script in a fresh subprocess of the venv's
python (MPLBACKEND=Agg, so plots draw without a display): a block may use what the blocks
before it on the same page defined, and read what the page's commands wrote. Each block is
compiled with the page as its file name and its own line numbers, so a traceback points at
the page's line; a failing block fails the test naming the page and the block's first line.
A block whose first line is a comment ``# (not run by the docs test: <reason>)`` is left
out; none is at present (the mdf and mat extras the pages use are in the test extra).

One test per page (parametrised). A command may take COMMAND_TIMEOUT_S, a page's python
blocks together PYTHON_TIMEOUT_S; the documented commands are sized to run within the
slow tests' budget (programme.md's console commands run a 600-engagement programme; its
python block the thesis's 60,000, about 10 s). The blocks must run without error; what
their comments say a line prints is checked by reading, not by the test.
"""

from __future__ import annotations

import json
import os
import re
import resource
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# what the commands may name relative to the repository root
LINKED = ("examples", "src", "benchmarks", "tests", "pyproject.toml")
BIN = Path(sys.executable).parent
# a command's wall-clock limit [s]: far above the slowest documented command measured
# (the local Dask cluster with cold workers, ~40 s on 2 cores), so only a hang trips it
COMMAND_TIMEOUT_S = 600
# a page's python blocks together [s]: far above the slowest page measured (io.md 13 s,
# programme.md 12 s with its 60,000-engagement programme, on 2 busy cores), so only a hang trips it
PYTHON_TIMEOUT_S = 600

_FENCE = re.compile(r"^\s*```+\s*([\w+-]*)")
_EXPECT = re.compile(r"#[^\n]*\bexit status (\d+)\b")
_SKIP = re.compile(r"#[^\n]*\(not run by the docs test: ([^)]*\S[^)]*)\)")


@dataclass(frozen=True)
class Command:
    page: str
    line: int       # 1-based line of the `$ ` in the page
    text: str       # the command as bash gets it (continuations joined)
    status: int     # expected exit status
    skip: str | None


def console_commands(path: Path) -> list[Command]:
    """The ``$ `` commands of every ```console block of ``path``, in order."""
    commands: list[Command] = []
    fence = None               # info string of the open fence, None outside one
    pending: list[str] = []    # a command continued with a trailing backslash
    start = 0
    for number, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        m = _FENCE.match(raw)
        if m:
            if fence is None:
                fence = m.group(1)
            else:
                assert not pending, f"{path.name}:{start}: a continued command runs past its block"
                fence = None
            continue
        if fence != "console":
            continue
        line = raw.strip()
        if pending:
            pending.append(line)
        elif line.startswith("$ "):
            pending, start = [line[2:]], number
        else:
            continue
        if pending[-1].endswith("\\"):
            continue
        text = "\n".join(pending)
        pending = []
        expect = _EXPECT.search(text)
        skip = _SKIP.search(text)
        commands.append(Command(path.name, start, text, int(expect.group(1)) if expect else 0,
                                skip.group(1).strip() if skip else None))
    return commands


@dataclass(frozen=True)
class PythonBlock:
    page: str
    line: int       # 1-based line, in the page, of the block's first line of code
    code: str
    skip: str | None


def python_blocks(path: Path) -> list[PythonBlock]:
    """The ```python blocks of ``path``, in order."""
    blocks: list[PythonBlock] = []
    fence = None
    lines: list[str] = []
    start = 0
    for number, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        m = _FENCE.match(raw)
        if m and fence is None:
            fence, lines, start = m.group(1), [], number + 1
            continue
        if m:
            if fence == "python":
                code = "\n".join(lines) + "\n"
                first = next((ln for ln in lines if ln.strip()), "")
                skip = _SKIP.search(first) if first.lstrip().startswith("#") else None
                blocks.append(PythonBlock(path.name, start, code, skip.group(1).strip() if skip else None))
            fence = None
            continue
        if fence == "python":
            lines.append(raw)
    assert fence is None, f"{path.name}: a ``` block is not closed"
    return blocks


# Runs a page's blocks (JSON on stdin) in one namespace; each block is compiled as the page
# itself, padded to its line there, so a traceback shows the page's line and its text.
_RUNNER = r"""
import json, sys, traceback
namespace = {"__name__": "__main__"}
for block in json.load(sys.stdin):
    print("docs test: running the block at " + block["where"], flush=True)
    try:
        code = compile("\n" * (block["line"] - 1) + block["code"], block["file"], "exec")
        exec(code, namespace)
    except BaseException:
        traceback.print_exc()
        print("docs test: the block at " + block["where"] + " failed", file=sys.stderr)
        sys.exit(1)
"""
_RUNNING = re.compile(r"docs test: running the block at (\S+)")


def test_console_blocks_are_found():
    """The parser sees the pages' commands (a guard against a test that runs nothing)."""
    readme = console_commands(ROOT / "README.md")
    assert len(readme) >= 10
    assert all(c.text.startswith("judderlab ") for c in readme), [c.text for c in readme]
    total = sum(len(console_commands(p)) for p in PAGES)
    assert total >= 40


def test_parser_reads_markers(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("\n".join([
        "text", "```console", "$ judderlab bench --json", "output line", "```",
        "```sh", "$ not-a-console-block", "```",
        "```console",
        "$ judderlab bench --fail-on-judder   # exit status 1: judder found",
        "$ judderlab a \\", "    --b c", "$ x --scheduler tcp://h:1   # (not run by the docs test: needs a scheduler)",
        "```",
    ]))
    got = console_commands(page)
    assert [(c.line, c.status, c.skip) for c in got] == [
        (3, 0, None), (10, 1, None), (11, 0, None), (13, 0, "needs a scheduler")]
    assert got[2].text == "judderlab a \\\n--b c"
    assert python_blocks(page) == []


def test_python_blocks_are_found(tmp_path):
    """The parser sees the pages' python blocks, their lines and the not-run marker."""
    assert sum(len(python_blocks(p)) for p in PAGES) >= 8
    page = tmp_path / "p.md"
    page.write_text("\n".join([
        "text", "```python", "x = 1", "", "print(x)", "```", "```console", "$ judderlab bench", "```",
        "```python", "# needs a GPU (not run by the docs test: no GPU here)", "y = 2", "```",
        "```py", "not python", "```",
    ]))
    got = python_blocks(page)
    assert [(b.line, b.skip) for b in got] == [(3, None), (11, "no GPU here")]
    assert got[0].code == "x = 1\n\nprint(x)\n"


def test_a_failing_block_is_named_by_its_page_line(tmp_path):
    """Blocks share one namespace; the failure names the block's first line, and the
    traceback the page's own line and its text."""
    page = tmp_path / "p.md"
    page.write_text("\n".join(["```python", "x = 1", "```", "text", "```python", "y = x + 1",
                                "assert y == 3, 'y is ' + str(y)", "```", ""]))
    blocks = python_blocks(page)
    assert [b.line for b in blocks] == [2, 6]
    _run_python_blocks(page, blocks[:1], tmp_path, _environment())
    with pytest.raises(pytest.fail.Exception) as failed:
        _run_python_blocks(page, blocks, tmp_path, _environment())
    message = str(failed.value)
    assert message.startswith("p.md:6: "), message
    assert f'File "{page}", line 7' in message and "assert y == 3" in message and "y is 2" in message


def _children_cpu() -> float:
    """CPU seconds (user + system) of the finished child processes and theirs."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _environment() -> dict:
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(BIN), env.get("PATH", "")])
    env["VIRTUAL_ENV"] = str(BIN.parent)
    for key in [k for k in env if k.startswith(("PYTEST_", "HYPOTHESIS_"))]:
        del env[key]          # a documented pytest run starts as from a shell, not as our worker
    env.pop("PYTHONPATH", None)
    env.pop("PYTHONHOME", None)
    # no terminal: plain output, no progress bars to slow the log
    env["NO_COLOR"] = "1"
    return env


# about 7 min of CPU over the pages (82 commands; the 8 python blocks ~40 s of it): `make test-slow`
# runs them, CI too
@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_page_commands_run_as_written(page, tmp_path):
    commands = console_commands(page)
    blocks = python_blocks(page)
    if not commands and not blocks:
        pytest.skip(f"{page.name} has no console or python block")
    if not (BIN / "judderlab").exists():
        pytest.fail(f"{BIN / 'judderlab'} not found: the tests run from the venv (make test)")
    for name in LINKED:
        (tmp_path / name).symlink_to(ROOT / name, target_is_directory=(ROOT / name).is_dir())
    env = _environment()
    timings = []
    for cmd in commands:
        where = f"{cmd.page}:{cmd.line}"
        if cmd.skip is not None:
            timings.append((where, None))
            continue
        t0, cpu0 = time.perf_counter(), _children_cpu()
        try:
            proc = subprocess.run(["bash", "-c", cmd.text], cwd=tmp_path, env=env, capture_output=True,
                                  text=True, timeout=COMMAND_TIMEOUT_S, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{where}: did not finish in {COMMAND_TIMEOUT_S} s: $ {cmd.text}")
        timings.append((where, (time.perf_counter() - t0, _children_cpu() - cpu0)))
        if proc.returncode != cmd.status:
            pytest.fail(f"{where}: exit status {proc.returncode}, the page expects {cmd.status}:\n"
                        f"$ {cmd.text}\n--- stdout (end) ---\n{proc.stdout[-3000:]}\n"
                        f"--- stderr (end) ---\n{proc.stderr[-3000:]}")
        if proc.returncode != 0:
            # an expected error is one of ours: a message, never a traceback
            assert "Traceback" not in proc.stderr, f"{where}: {proc.stderr[-3000:]}"
    run = [b for b in blocks if b.skip is None]
    if run:
        timings.append((f"{page.name}: {len(run)} python blocks", _run_python_blocks(page, run, tmp_path, env)))
    elif blocks:
        timings.append((f"{page.name}: {len(blocks)} python blocks", None))
    report = "\n".join(f"  {w}: " + ("skipped" if s is None else f"{s[0]:.1f} s wall, {s[1]:.1f} s CPU")
                       for w, s in timings)
    wall, cpu = (sum(s[k] for _, s in timings if s is not None) for k in (0, 1))
    print(f"{page.name}: {len(commands)} commands, {len(blocks)} python blocks, {wall:.1f} s wall, "
          f"{cpu:.1f} s CPU\n{report}")


def _run_python_blocks(page: Path, blocks: list[PythonBlock], cwd: Path, env: dict) -> tuple[float, float]:
    """Run ``blocks`` as one script in a fresh python; fail naming the block that failed."""
    payload = json.dumps([{"where": f"{b.page}:{b.line}", "file": str(page), "line": b.line, "code": b.code}
                          for b in blocks])
    t0, cpu0 = time.perf_counter(), _children_cpu()
    try:
        proc = subprocess.run([sys.executable, "-c", _RUNNER], cwd=cwd, env={**env, "MPLBACKEND": "Agg"},
                              input=payload, capture_output=True, text=True, timeout=PYTHON_TIMEOUT_S)
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        running = _RUNNING.findall(out)
        pytest.fail(f"{page.name}: the python blocks did not finish in {PYTHON_TIMEOUT_S} s "
                    f"(running the block at {running[-1] if running else '?'})")
    if proc.returncode != 0:
        running = _RUNNING.findall(proc.stdout)
        pytest.fail(f"{running[-1] if running else page.name}: the python block starting on this line "
                    f"failed (exit status {proc.returncode}):\n--- stdout (end) ---\n{proc.stdout[-3000:]}\n"
                    f"--- stderr (end) ---\n{proc.stderr[-5000:]}")
    return time.perf_counter() - t0, _children_cpu() - cpu0


def test_skips_are_rare_and_explained():
    """Only the commands listed here are left out, each with its reason on the page: one
    needs a Dask scheduler on the network; three run the engine's property test, a file
    of this suite (ci size; the nightly size takes minutes): the suite runs it itself."""
    allowed = {"programme.md": ["--scheduler tcp://"],
               "engine.md": ["python -m pytest -q tests/integration/test_engine_property.py"]}
    skipped = [c for p in PAGES for c in console_commands(p) if c.skip is not None]
    # no python block is left out: every extra the pages' blocks use is in the test extra
    assert not [f"{b.page}:{b.line}" for p in PAGES for b in python_blocks(p) if b.skip is not None]
    unexpected = [f"{c.page}:{c.line}: {c.text}" for c in skipped
                  if not any(key in c.text for key in allowed.get(c.page, []))]
    assert not unexpected
    assert len(skipped) <= 4, [f"{c.page}:{c.line}" for c in skipped]
    property_test = ROOT / "tests" / "integration" / "test_engine_property.py"
    assert property_test.is_file(), "engine.md names a test file that is gone"
