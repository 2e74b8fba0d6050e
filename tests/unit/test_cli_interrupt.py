"""Ctrl-C: exit status 130 with ``aborted`` on stderr (typer turned the KeyboardInterrupt into
a silent Exit(130)); a long ``launch-mc --out DIR`` stops within a chunk and keeps its
finished chunks in DIR, which the same command then resumes from."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from judderlab.cli import EXIT_INTERRUPTED, main

LAW = "linear(mu0=0.43, gradient=-0.0015)"


def test_a_keyboard_interrupt_exits_130_with_a_message(monkeypatch, capsys):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("judderlab.cli.programme.run_launch_mc_command", interrupted)
    assert main(["launch-mc", "--law", LAW, "-n", "2"]) == EXIT_INTERRUPTED == 130
    assert capsys.readouterr().err.strip() == "aborted"


def _interrupt_launch_mc(out, args, wait):
    """Run ``judderlab launch-mc ARGS --out OUT``, send SIGINT once a finished chunk is in
    OUT (within ``wait`` s); returns (exit status, stderr, seconds from the signal to the exit)."""
    proc = subprocess.Popen([sys.executable, "-m", "judderlab", "launch-mc", "--law", LAW, *args, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + wait
        while not list(out.glob("chunks/launches_*.npz")):  # a chunk written whole
            assert proc.poll() is None and time.monotonic() < deadline, "no chunk finished"
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        sent = time.monotonic()
        _, err = proc.communicate(timeout=60)
        return proc.returncode, err.decode(), time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_sigint_stops_launch_mc_promptly_and_keeps_its_finished_chunks(tmp_path):
    from judderlab.atomic import check_output_directory

    out = tmp_path / "run"
    status, err, waited = _interrupt_launch_mc(out, ["-n", "20000"], wait=120.0)
    assert status == 130 and err.strip().endswith("aborted")
    # a chunk of 256 launches takes about 0.3 s here; 5 s leaves room for a loaded machine and
    # still fails a run that finishes the remaining 19,000 launches (about 25 s)
    assert waited < 5.0
    assert sorted(p.name for p in out.iterdir()) == ["chunks"]  # no half-written run files
    chunks = list((out / "chunks").iterdir())
    assert chunks and all(p.name.startswith("launches_") and p.suffix == ".npz" for p in chunks)
    check_output_directory(out, resumable=True)  # the same command resumes in it


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_sigint_stops_a_long_chunk_at_its_next_kernel_call(tmp_path):
    """With chunks of 10,000 launches, Ctrl-C while a chunk's engine run goes does not wait
    for the chunk (about 4-5 s of kernel on two cores here, twice that loaded): the run stops
    at its next kernel call of at most 512 launches (run_setup's cancel event, set as the
    pipeline closes), 0.3-0.5 s here. The signal comes once the first chunk is kept, while
    the second one's engine run is under way (its set-up took place while the first ran)."""
    out = tmp_path / "run"
    status, err, waited = _interrupt_launch_mc(out, ["-n", "30000", "--chunk-size", "10000"], wait=240.0)
    assert status == 130 and err.strip().endswith("aborted")
    # 3 s: several kernel calls of 512 launches on a loaded machine; a run that waits for the
    # chunk needs 4-10 s (5.6 s measured before the cancel event)
    assert waited < 3.0
    assert [p.suffix for p in (out / "chunks").iterdir()] == [".npz"]  # the first chunk, nothing else
