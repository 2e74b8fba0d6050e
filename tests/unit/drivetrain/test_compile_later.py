"""judderlab._compile_later: a command line run that took the generic kernel because the
generated one was not compiled asks for it to be compiled in the background, once, for
the runs that follow; library calls, JUDDERLAB_BACKGROUND_COMPILE=0 and a kernel being
compiled by another command start nothing."""

from __future__ import annotations

import io
import pickle

import pytest

from judderlab import _compile_later


class _FakeChild:
    """subprocess.Popen's stand-in: what would have been started, and the job sent to it."""

    started: list = []

    def __init__(self, argv, **kw):
        started = _FakeChild.started

        class _Stdin(io.BytesIO):
            def close(self):
                if not self.closed:
                    started.append((argv, kw, pickle.loads(self.getvalue())))
                super().close()

        self.stdin = _Stdin()


@pytest.fixture
def fake(monkeypatch):
    """The cache folder (the suite's own: a fresh one would compile the generic kernel
    again, minutes), no child started for real, the markers made removed afterwards."""
    import subprocess

    from judderlab._codegen import cache_dir

    monkeypatch.setenv("JUDDERLAB_BACKGROUND_COMPILE", "1")
    monkeypatch.setattr(subprocess, "Popen", _FakeChild)
    monkeypatch.setattr(_compile_later, "_PENDING", {})
    monkeypatch.setattr(_compile_later, "_DONE", set())
    _FakeChild.started = []
    folder = cache_dir()
    marker = folder / f"{_module_name()}.compiling"
    marker.unlink(missing_ok=True)
    yield folder
    _compile_later.enable(False)
    marker.unlink(missing_ok=True)


def _module_name() -> str:
    from judderlab._codegen import module_name
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    return module_name("topology", _topology.generated_source(_never_compiled_topology(), for_registered_laws()))


def _kernel_with_one_signature():
    """The generic kernel module after a small generic run (its _jl_run has run once here)."""
    from judderlab.bench.preset import bench_network
    from judderlab.drivetrain import simulate_batch
    from judderlab.drivetrain._kernel import for_registered_laws
    from judderlab.friction.registry import parse_law

    simulate_batch([bench_network(parse_law("linear(0.4, 0.001)"))], t_end=0.01, kernel="generic")
    return for_registered_laws()


def _never_compiled_topology():
    from .test_generated_kernel import _topo

    return _topo("opening_clutch", kin_angles=True)  # (see test_compiled_on_disk)


def test_a_command_line_run_starts_one_background_compile(fake):
    kmod = _kernel_with_one_signature()
    if len(kmod._jl_run.signatures) != 1:
        pytest.skip("the generic kernel ran with several argument types in this process")
    _compile_later.enable(True)
    _compile_later.request(_never_compiled_topology(), kmod)
    _compile_later.start()
    assert len(_FakeChild.started) == 1
    argv, kw, job = _FakeChild.started[0]
    marker = fake / f"{_module_name()}.compiling"
    assert argv[1:] == ["-m", "judderlab._compile_later", str(marker)] and kw["start_new_session"]
    assert job["kernel"] == kmod.__name__ and job["signature"] == kmod._jl_run.signatures[0]
    assert job["topology"] == _module_name() and (fake / f"{job['topology']}.py").is_file()
    assert marker.is_file()  # until the child ends
    _compile_later.request(_never_compiled_topology(), kmod)  # asked again in the same process: no
    _compile_later.start()
    assert len(_FakeChild.started) == 1
    # and this process's later runs stay generic even once the compile is on disk: a run cut
    # into chunks must not change kernels halfway (the two agree to round-off, not the bit)
    assert _compile_later.asked(_never_compiled_topology(), kmod)


def test_nothing_is_started_from_library_calls_when_disabled_or_when_compiling_elsewhere(fake, monkeypatch):
    kmod = _kernel_with_one_signature()
    _compile_later.request(_never_compiled_topology(), kmod)  # not enabled: a library call
    _compile_later.start()
    _compile_later.enable(True)
    monkeypatch.setenv("JUDDERLAB_BACKGROUND_COMPILE", "0")
    _compile_later.request(_never_compiled_topology(), kmod)
    _compile_later.start()
    assert _FakeChild.started == []
    monkeypatch.setenv("JUDDERLAB_BACKGROUND_COMPILE", "1")
    (fake / f"{_module_name()}.compiling").touch()  # another command compiles it now
    _compile_later.request(_never_compiled_topology(), kmod)
    _compile_later.start()
    assert _FakeChild.started == []


@pytest.mark.parametrize("sent", [
    pickle.dumps({"kernel": "_jlgen_kernel_not_these_laws", "topology": "_jlgen_topology_x", "signature": None}),
    b"",  # the parent died before it wrote the job
])
def test_the_child_stops_on_laws_it_does_not_have_or_no_job_and_removes_the_marker(tmp_path, monkeypatch, sent):
    marker = tmp_path / "x.compiling"
    marker.touch()
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(sent)))
    monkeypatch.setattr("sys.argv", ["_compile_later", str(marker)])
    monkeypatch.setattr("os.nice", lambda n: 0)  # (not lower this test process's priority)
    if sent:
        assert _compile_later.main() == 0
    else:
        with pytest.raises(EOFError):
            _compile_later.main()
    assert not marker.exists()


def test_a_failure_to_start_never_fails_the_run(fake, monkeypatch):
    import subprocess

    kmod = _kernel_with_one_signature()

    def broken(*a, **k):
        raise TypeError("cannot pickle")

    monkeypatch.setattr(subprocess, "Popen", broken)
    _compile_later.enable(True)
    _compile_later.request(_never_compiled_topology(), kmod)
    _compile_later.start()  # no exception
    assert not (fake / f"{_module_name()}.compiling").exists()


def test_a_kernel_not_run_yet_is_left_pending(fake, monkeypatch):
    """A request whose generic kernel has not run in this process yet (another thread's run
    that has not made its calls) is not started by another run's end, nor dropped."""
    from types import SimpleNamespace

    unrun = SimpleNamespace(__name__="_jlgen_kernel_unrun", _jl_run=SimpleNamespace(signatures=[]))
    monkeypatch.setitem(_compile_later._PENDING, "_jlgen_topology_unrun", unrun)
    _compile_later.start()
    assert _FakeChild.started == [] and "_jlgen_topology_unrun" in _compile_later._PENDING


@pytest.mark.parametrize("value", ["off", "false", "2"])
def test_an_unknown_setting_is_refused_by_name(fake, monkeypatch, value):
    """JUDDERLAB_BACKGROUND_COMPILE is 0 or 1 (or unset): another value is not guessed at."""
    from judderlab.errors import ModelError

    monkeypatch.setenv("JUDDERLAB_BACKGROUND_COMPILE", value)
    _compile_later.enable(True)
    with pytest.raises(ModelError, match="JUDDERLAB_BACKGROUND_COMPILE") as err:
        _compile_later.request(_never_compiled_topology(), _kernel_with_one_signature())
    assert repr(value) in str(err.value)
