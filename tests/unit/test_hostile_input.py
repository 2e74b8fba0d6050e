"""Hostile input and broken machines (issue 15): each numbered case of the issue as a test.

Behaviour stated per test. Every command must end with exit status 0 (ok), 1 (judder
found under --fail-on-judder), 2 (bad input or environment, message naming the file) or
3 (internal error, one line and where to report it); never a traceback without
--debug, never an output left behind by a refusal, never an input changed.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import threading
import time
from pathlib import Path

import pytest

import judderlab
from judderlab.cli import main

PACKAGE = Path(judderlab.__file__).parent
REPO = PACKAGE.parents[1]
F8 = PACKAGE / "friction" / "data" / "gregori2010_F8.toml"
MODEL = REPO / "examples" / "wear_dyno_engagement.toml"
LAW = "linear(mu0=0.43, slope=-0.0015)"


def _run(argv, capsys):
    status = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in err, err
    return status, out, err


def _mknod_chr(path: Path) -> None:
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except (PermissionError, OSError) as exc:
        pytest.skip(f"mknod not permitted here ({exc})")


# --- case 1, 11: simulate --out refuses non-regular targets and existing files ---------------
def test_simulate_out_on_a_device_node_exits_2_and_keeps_the_device(tmp_path, capsys):
    node = tmp_path / "fakenull"
    _mknod_chr(node)
    status, _, err = _run(["simulate", str(MODEL), "--out", str(node)], capsys)
    assert status == 2
    assert "is a character device; judderlab writes only regular files" in err
    assert stat.S_ISCHR(os.lstat(node).st_mode)  # still the device, not a file


@pytest.mark.parametrize("kind", ["fifo", "dir", "link-to-dir", "link-loop", "dangling"])
def test_simulate_out_on_other_non_regular_targets_exits_2(tmp_path, capsys, kind):
    target = tmp_path / "target.csv"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "dir":
        target.mkdir()
    elif kind == "link-to-dir":
        (tmp_path / "d").mkdir()
        target.symlink_to(tmp_path / "d")
    elif kind == "link-loop":
        target.symlink_to(target)
    else:
        target.symlink_to(tmp_path / "nowhere" / "x.csv")
    t0 = time.perf_counter()
    status, _, err = _run(["simulate", str(MODEL), "--out", str(target)], capsys)
    assert status == 2
    assert str(target) in err
    assert time.perf_counter() - t0 < 30.0  # refused before the simulation (5 s of engagement)
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []  # no temp file


def test_simulate_refuses_an_existing_result_without_overwrite(tmp_path, capsys):
    out = tmp_path / "r.csv"
    out.write_text("keep me\n")
    status, _, err = _run(["simulate", str(MODEL), "--out", str(out)], capsys)
    assert status == 2
    assert "exists; pass --overwrite to replace it" in err
    assert out.read_text() == "keep me\n"


# --- the output helper itself ----------------------------------------------------------------
def test_write_atomic_cleans_its_temp_file_on_failure_and_stale_ones_of_killed_runs(tmp_path):
    from judderlab.atomic import write_atomic, write_text_atomic
    from judderlab.errors import OutputError

    target = tmp_path / "a.csv"

    def broken(tmp):
        Path(tmp).write_text("half")
        raise RuntimeError("disk gone")

    with pytest.raises(RuntimeError):
        write_atomic(target, broken)
    assert list(tmp_path.iterdir()) == []
    # a killed run's temporary: its process (pid 2**22 + 7 is above Linux's pid_max) is gone
    stale = tmp_path / f".a.csv.{2**22 + 7}-abcdefgh.tmp"
    stale.write_text("left behind by kill -9")
    write_text_atomic(target, "x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]
    with pytest.raises(OutputError, match="exists; pass --overwrite"):
        write_text_atomic(target, "y", overwrite=False)
    assert target.read_text() == "x"


def test_write_atomic_turns_an_os_failure_into_an_output_error(tmp_path):
    from judderlab.atomic import write_atomic
    from judderlab.errors import OutputError

    def full_disk(tmp):
        raise OSError(28, "No space left on device")

    with pytest.raises(OutputError, match="could not be written: no space left on device"):
        write_atomic(tmp_path / "a.csv", full_disk)
    assert list(tmp_path.iterdir()) == []


def test_output_directory_is_committed_whole_or_not_at_all(tmp_path):
    from judderlab.atomic import output_directory, write_text_atomic
    from judderlab.errors import OutputError

    out = tmp_path / "run"
    with output_directory(out) as stage:
        write_text_atomic(stage / "run.json", '{"seed": 1}')
        write_text_atomic(stage / "stages.json", "[1]")
        assert not out.exists()  # nothing visible until the commit
    assert sorted(p.name for p in out.iterdir()) == ["run.json", "stages.json"]
    # a second run killed half-way (an exception) leaves the first run intact, no temp folder
    with pytest.raises(KeyboardInterrupt):
        with output_directory(out, overwrite=True) as stage:
            write_text_atomic(stage / "stages.json", "[2]")
            raise KeyboardInterrupt
    assert (out / "stages.json").read_text() == "[1]"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    with pytest.raises(OutputError, match="exists; pass --overwrite"):
        with output_directory(out):
            pass
    # a folder of other files is never replaced, even with overwrite
    home = tmp_path / "home"
    home.mkdir()
    (home / "thesis.tex").write_text("precious")
    with pytest.raises(OutputError, match="is not a judderlab output folder"):
        with output_directory(home, overwrite=True):
            pass
    assert (home / "thesis.tex").read_text() == "precious"


def test_output_directory_carries_the_finished_chunks_over(tmp_path):
    from judderlab.atomic import output_directory, write_text_atomic

    out = tmp_path / "prog"
    (out / "chunks").mkdir(parents=True)
    (out / "chunks" / "c_1.npz").write_bytes(b"chunk")
    with output_directory(out, keep=("chunks",), resumable=True) as stage:
        write_text_atomic(stage / "run.json", "{}")
    assert (out / "chunks" / "c_1.npz").read_bytes() == b"chunk"
    assert (out / "run.json").is_file()


# --- case 19, 5: a refusal leaves no files; the programme folder is one run ---------------
def test_programme_with_its_input_inside_the_output_folder_writes_nothing(tmp_path, capsys):
    d = tmp_path / "DIR"
    d.mkdir()
    (d / "stages.json").write_bytes(F8.read_bytes())
    before = sorted(p.name for p in d.rglob("*"))
    status, _, err = _run(["-q", "programme", str(d / "stages.json"), "-n", "30", "--out", str(d)], capsys)
    assert status == 2
    assert "holds the input" in err and "never overwrites an input" in err
    assert sorted(p.name for p in d.rglob("*")) == before  # no chunks/ written
    assert (d / "stages.json").read_bytes() == F8.read_bytes()


# --- case 2: special files as inputs ---------------------------------------------------------
def _with_timeout(fn, seconds=20.0):
    result = {}

    def target():
        try:
            result["status"] = fn()
        except BaseException as exc:  # noqa: BLE001
            result["exc"] = exc

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"hung for more than {seconds} s"
    if "exc" in result:
        raise result["exc"]
    return result["status"]


@pytest.mark.parametrize("command", [["bench"], ["report", "--out", "OUT"], ["programme"], ["launch"],
                                     ["simulate", "--out", "OUT"], ["identify", "--out", "OUT.toml"]])
def test_a_fifo_input_is_refused_and_never_blocks(tmp_path, capsys, command):
    fifo = tmp_path / ("x.csv" if command[0] == "identify" else "x.toml")
    os.mkfifo(fifo)
    argv = [command[0], str(fifo)] + [str(tmp_path / w.lower()) if w.startswith("OUT") else w for w in command[1:]]
    status = _with_timeout(lambda: main(argv))
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err
    assert "FIFO" in err and str(fifo) in err
    assert [p.name for p in tmp_path.iterdir()] == [fifo.name]  # no output, not even a partial one


def test_a_link_to_dev_zero_is_refused_without_reading_it(tmp_path, capsys):
    link = tmp_path / "m.toml"
    link.symlink_to("/dev/zero")
    status = _with_timeout(lambda: main(["bench", str(link)]))
    err = capsys.readouterr().err
    assert status == 2
    assert "is a character device (a link to /dev/zero), not a material file" in err


def test_a_symlink_loop_is_named_as_such(tmp_path):
    from judderlab.errors import InputFileError
    from judderlab.tomlfile import read_toml

    loop = tmp_path / "loop.toml"
    loop.symlink_to(loop)
    with pytest.raises(InputFileError, match="is a symbolic link loop"):
        read_toml(loop, "material")


def test_an_input_above_its_size_bound_is_refused_before_reading(tmp_path):
    from judderlab.errors import InputFileError
    from judderlab.inputfile import SIZE_LIMITS, read_input_bytes

    big = tmp_path / "big.toml"
    with open(big, "wb") as fh:  # sparse: no disk used
        fh.truncate(SIZE_LIMITS["toml"] + 1)
    with pytest.raises(InputFileError, match=r"is 16\.0 MiB, above the bound of 16\.0 MiB for a material file"):
        read_input_bytes(big, "material", kind="toml")


def _launch_dir(tmp_path: Path, vehicle_entry) -> Path:
    d = tmp_path / "launch-run"
    d.mkdir()
    (d / "launches.json").write_text("[]")
    (d / "run.json").write_text(json.dumps({"command": "judderlab launch", "vehicle_file": vehicle_entry,
                                            "conditions": []}))
    return d


@pytest.mark.parametrize("entry", ["/dev/zero", {"path": "/dev/zero", "sha256": "0" * 64},
                                   {"path": "/etc/hostname"}, {"path": "/etc/hostname", "sha256": "0" * 64}])
def test_report_does_not_open_a_file_a_tampered_run_names_outside_its_folder(tmp_path, entry):
    from judderlab.errors import InputFileError
    from judderlab.report.inputs import named_file

    d = _launch_dir(tmp_path, entry)
    t0 = time.perf_counter()
    with pytest.raises(InputFileError, match="not a vehicle file|outside the run folder"):
        named_file(d, entry, "vehicle file")
    assert time.perf_counter() - t0 < 5.0


def test_report_reads_an_outside_file_only_with_its_recorded_sha256_and_says_so(tmp_path):
    from judderlab.provenance import sha256_of
    from judderlab.report.inputs import named_file

    d = _launch_dir(tmp_path, None)
    notes: list = []
    entry = {"path": str(F8), "sha256": sha256_of(F8)}
    assert named_file(d, entry, "material file", notes) == F8
    assert len(notes) == 1 and "outside the run folder" in notes[0]


def test_report_of_a_tampered_launch_run_naming_dev_zero_finishes(tmp_path, capsys):
    d = _launch_dir(tmp_path, "/dev/zero")
    status = _with_timeout(lambda: main(["-q", "report", str(d), "--no-bench", "--out", str(tmp_path / "R")]), 60)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert status == 0, err
    html = (tmp_path / "R" / "report.html").read_text(encoding="utf-8")
    assert "/dev/zero" in html and "not a vehicle file" in html


_TRACE_HEAD = ('# {"material": "law", "condition": "linear(mu0=0.43, slope=-0.0015)", "speed_rpm": 500.0, '
               '"damping_Nms": 0.363, "coupled_window_s": [0.4, 2.3], "free_window_s": [2.36, 4.31]}\n'
               "# units: s,rad,rad/s\nt,angle,speed\n")


@pytest.mark.parametrize("head, rows, fragment", [
    (_TRACE_HEAD, "0,0,0\na,b,c\n", "could not convert string 'a'"),  # text where numbers belong
    (_TRACE_HEAD, "0,0,0\n1,2\n", "not a bench trace"),  # a short row
    (_TRACE_HEAD, "0,0\n1,2\n", "2 values per row for 3 columns"),  # every row short
    (_TRACE_HEAD.replace('"speed_rpm": 500.0', '"speed_rpm": "fast"'), "0,0,0\n", "could not convert"),
    (_TRACE_HEAD.replace('"free_window_s": [2.36, 4.31]', '"free_window_s": 1'), "0,0,0\n", "not a bench trace"),
])
def test_a_tampered_bench_trace_is_an_input_error_naming_it(tmp_path, head, rows, fragment):
    # tampered saved runs: read_trace_csv raised ValueError/TypeError (exit 3 from report)
    from judderlab.errors import InputFileError
    from judderlab.report.inputs import read_trace_csv

    good = tmp_path / "good.csv"
    good.write_text(_TRACE_HEAD + "0,0,0\n0.001,0.1,2.0\n", encoding="utf-8")
    assert read_trace_csv(good).speed_rpm == 500.0  # the seed itself is read
    bad = tmp_path / "trace.csv"
    bad.write_text(head + rows, encoding="utf-8")
    with pytest.raises(InputFileError, match=fragment) as info:
        read_trace_csv(bad)
    assert str(bad) in str(info.value)


@pytest.mark.parametrize("axis", [1, "x", [1, 2], None])
def test_a_map_summary_whose_axis_is_not_a_table_is_refused_naming_it(tmp_path, capsys, axis):
    # map.json with "x": 1 crashed the report's map section (AttributeError, exit 3)
    d = tmp_path / "map-run"
    d.mkdir()
    (d / "map.json").write_text(json.dumps({"x": axis, "y": {"name": "slope", "count": 2}, "points": 4}))
    (d / "map.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (d / "map.csv").write_text("damping,slope,growth_sim_per_s\n")
    status, _, err = _run(["-q", "report", str(d), "--no-bench", "--out", str(tmp_path / "R")], capsys)
    assert status == 2, err
    assert f"{d / 'map.json'}: not a map summary (expected the x and y axes as tables)" in err
    assert not (tmp_path / "R").exists()


# --- case 3, 4: terminal-safe and HTML-safe text -------------------------------------------
def test_terminal_safe_escapes_controls_and_bidi_overrides():
    from judderlab.safetext import html_safe, markup_safe, terminal_safe

    hostile = "F8\x1b]0;pwned\x07\x1b[2J\u202etxt.exe\x9b"
    safe = terminal_safe(hostile)
    assert safe == "F8\\x1b]0;pwned\\x07\\x1b[2J\\u202etxt.exe\\x9b"
    assert not any(ord(c) < 0x20 or 0x7F <= ord(c) <= 0x9F or c == "\u202e" for c in safe)
    assert terminal_safe("two\nlines") == "two\nlines"
    assert markup_safe("a\nb[bold]") == "a\\nb\\[bold]"
    assert html_safe("<b>\u202e</b>") == "&lt;b&gt;\\u202e&lt;/b&gt;"


def test_an_escape_sequence_in_a_material_name_reaches_the_terminal_escaped(tmp_path, capsys):
    text = F8.read_text(encoding="utf-8").replace('name = "F8"', 'name = "F8\\u001b]0;x\\u0007\\u001b[2J"', 1)
    m = tmp_path / "evil.toml"
    m.write_text(text, encoding="utf-8")
    status = main(["-q", "bench", str(m), "--condition", "60C", "--damping", "0.363"])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert "\x1b" not in out and "\x07" not in out
    assert "\\x1b]0;x\\x07" in out


def test_an_escape_sequence_in_an_error_message_is_escaped(tmp_path, capsys):
    text = F8.read_text(encoding="utf-8").replace('name = "F8"', 'name = "F8"\n"bad\\u001b[2Jkey" = 1', 1)
    m = tmp_path / "evil.toml"
    m.write_text(text, encoding="utf-8")
    status, _, err = _run(["bench", str(m)], capsys)
    assert status == 2
    assert "\x1b" not in err and "bad\\x1b[2Jkey" in err


# --- case 12, 13: unbounded work --------------------------------------------------------------
@pytest.mark.parametrize("old, new, fragment", [
    ('t_end = "5 s"', 't_end = "1e6 s"', "simulation.t_end: the run needs about"),
    ('t_end = "5 s"', "t_end = 1e308", "an unbounded number of state-steps"),
    ('output_interval = "1 ms"', 'output_interval = "1 ns"', "simulation.output_interval"),
])
def test_simulate_refuses_a_run_above_the_work_limit_with_the_estimate(tmp_path, capsys, old, new, fragment):
    text = MODEL.read_text(encoding="utf-8")
    assert old in text
    model = tmp_path / "m.toml"
    model.write_text(text.replace(old, new, 1), encoding="utf-8")
    t0 = time.perf_counter()
    status, _, err = _run(["simulate", str(model), "--out", str(tmp_path / "r.csv")], capsys)
    assert status == 2
    assert fragment in err and "--max-work" in err and "m.toml" in err
    assert time.perf_counter() - t0 < 30.0
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.parametrize("argv, fragment", [
    (["map", "--preset", "bench", "--x", "damping=0.01:0.4:10000", "--y", "slope=-0.02:0.02:10000"],
     "a 10,000 x 10,000 map has 100,000,000 grid points"),
    (["programme", str(F8), "--engagements", "1000000000000"],
     "1,000,000,000,000 engagements is above the limit of 10,000,000"),
    (["launch-mc", "--law", LAW, "--launches", "100000000"], "100,000,000 launches is above the limit"),
])
def test_unbounded_jobs_are_refused_before_they_start(tmp_path, capsys, argv, fragment):
    t0 = time.perf_counter()
    status, _, err = _run(argv, capsys)
    assert status == 2
    assert fragment in err
    assert time.perf_counter() - t0 < 30.0


# The library entry points are bounded by the same estimator: a caller of simulate() or
# simulate_batch() is refused before any array is sized by the time grid, the message naming
# the Python parameter that made the job large and the keyword that raises the limit.
@pytest.mark.parametrize("solver", ["reference", "batch"])
@pytest.mark.parametrize("kwargs, field", [
    (dict(t_end=1e6), "t_end"),  # 1e9 steps of 1 ms x 3 states = 3e9 > 2e9
    (dict(t_end=1e308), "t_end"),  # t_end / step overflows: the estimate is unbounded
    (dict(t_end=5.0, output_interval=1e-300), "output_interval"),
    (dict(t_end=5.0, output_interval=1e-9), "output_interval"),  # 5e9 samples
])
def test_library_simulate_refuses_a_run_above_the_work_limit(solver, kwargs, field):
    from judderlab.drivetrain import simulate
    from judderlab.drivetrain.modelfile import load_model
    from judderlab.errors import WorkLimitError

    net = load_model(MODEL).network
    t0 = time.perf_counter()
    with pytest.raises(WorkLimitError) as info:
        simulate(net, solver=solver, **kwargs)
    assert time.perf_counter() - t0 < 5.0  # refused from the sizes alone
    assert info.value.field == field
    assert "max_work=N" in str(info.value) and "--max-work" not in str(info.value)
    assert "state-steps" in str(info.value)


def test_library_batch_limits_count_every_member_and_the_engine_step():
    from judderlab.drivetrain import simulate_batch, with_parameters
    from judderlab.drivetrain.modelfile import load_model
    from judderlab.errors import WorkLimitError

    net = load_model(REPO / "examples" / "judder_bench.toml").network  # 4.5 s at 1 ms, 3 states
    # 6,000 members x 4,501 samples x 16 columns (time and 3 per component) = 4.3e8 recorded
    # values > 2e8 (BATCH_OUTPUT_LIMIT, 1.6 GB)
    with pytest.raises(WorkLimitError, match=r"4,501 samples x 16 columns x 6,000 members.*max_work=N") as info:
        simulate_batch([net] * 6000, t_end=4.5)
    assert info.value.field == "output_interval"
    with pytest.raises(WorkLimitError) as info:  # a given step of 1 ns: 4.5e9 steps
        simulate_batch([net], t_end=4.5, dt=1e-9)
    assert info.value.field == "dt"
    # a bar of 1e16 N*m/rad on 0.035 kg*m^2: omega = 5.3e8 rad/s, the engine's stable step
    # 1.9e-9 s, 2.4e9 steps x 3 states = 7e9 state-steps, refused before the kernel starts
    stiff = with_parameters(net, {"bar.stiffness": 1e16})
    t0 = time.perf_counter()
    with pytest.raises(WorkLimitError, match="increase dt") as info:
        simulate_batch([stiff], t_end=4.5)
    assert info.value.field == "dt" and time.perf_counter() - t0 < 5.0


def test_max_work_raises_the_library_limit_and_the_cli_passes_it_on(tmp_path, capsys, monkeypatch):
    from judderlab import limits
    from judderlab.drivetrain import simulate, simulate_batch
    from judderlab.drivetrain.modelfile import load_model
    from judderlab.errors import WorkLimitError

    loaded = load_model(MODEL)  # 5 s at 1 ms: 5,000 steps x 3 states = 15,000 state-steps
    monkeypatch.setattr(limits, "SIMULATION_WORK_LIMIT", 1e3)
    with pytest.raises(WorkLimitError):
        simulate(loaded.network, t_end=loaded.t_end, output_interval=loaded.output_interval)
    with pytest.raises(WorkLimitError):
        simulate_batch([loaded.network], t_end=loaded.t_end, output_interval=loaded.output_interval)
    assert simulate_batch([loaded.network], t_end=loaded.t_end, output_interval=loaded.output_interval,
                          max_work=1e5).status == ["ok"]
    # the command line's --max-work reaches the library: without it the run is refused there
    status, _, err = _run(["simulate", str(MODEL), "--out", str(tmp_path / "r.csv"), "--max-work", "1e5"],
                          capsys)
    assert status == 0, err
    assert (tmp_path / "r.csv").is_file()


def test_csv_duplicate_header_check_is_linear(tmp_path):
    from judderlab.errors import InputFileError
    from judderlab.io import read_csv as read_record

    names = [f"c{k}" for k in range(100_000)] + ["c7"]
    f = tmp_path / "wide.csv"
    f.write_text(",".join(names) + "\n" + ",".join("1" for _ in names) + "\n")
    t0 = time.perf_counter()
    with pytest.raises(InputFileError, match="column name appears twice"):
        read_record(f)
    assert time.perf_counter() - t0 < 10.0  # was 96 s with names.count per name


def test_csv_reader_bounds_a_single_huge_line(tmp_path, monkeypatch):
    import judderlab.io.csv as jcsv
    from judderlab.errors import InputFileError
    from judderlab.io import read_csv as read_record

    monkeypatch.setattr(jcsv, "MAX_LINE_CHARS", 1000)
    f = tmp_path / "long.csv"
    f.write_text("time" + ",x" * 5000 + "\n")
    with pytest.raises(InputFileError, match="longer than 1,000 characters"):
        read_record(f)


# --- case 17 (part), 18: internal errors get status 3 ----------------------------------------
def test_an_internal_error_exits_3_with_a_message_and_no_traceback(monkeypatch, capsys):
    import judderlab.drivetrain.modelfile as mf

    def crash(path):
        raise ZeroDivisionError("simulated bug")

    monkeypatch.setattr(mf, "load_model", crash)
    status = main(["simulate", str(MODEL), "--out", "/nonexistent-dir/r.csv"])
    err = capsys.readouterr().err
    assert status == 3
    assert "internal error: ZeroDivisionError: simulated bug" in err
    assert "please report it to the judderlab maintainers" in err
    assert "Traceback" not in err


def test_debug_shows_the_traceback_of_an_internal_error(monkeypatch, capsys):
    import judderlab.drivetrain.modelfile as mf

    monkeypatch.setattr(mf, "load_model", lambda path: 1 / 0)
    assert main(["--debug", "simulate", str(MODEL), "--out", "/nonexistent-dir/r.csv"]) == 3
    assert "Traceback" in capsys.readouterr().err


def test_an_os_error_exits_2_and_debug_shows_where_it_came_from(monkeypatch, capsys):
    import judderlab.drivetrain.modelfile as mf

    def vanish(path):
        raise FileNotFoundError(2, "No such file or directory", "/gone/model.toml")

    monkeypatch.setattr(mf, "load_model", vanish)
    assert main(["simulate", str(MODEL), "--out", "/nonexistent-dir/r.csv"]) == 2
    err = capsys.readouterr().err
    assert "error: /gone/model.toml: " in err and "Traceback" not in err
    assert main(["--debug", "simulate", str(MODEL), "--out", "/nonexistent-dir/r.csv"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "in vanish" in err and "error: /gone/model.toml: " in err


def test_a_read_only_folder_exits_2_without_traceback(tmp_path, capsys):
    if os.geteuid() == 0:
        # root writes into read-only folders: use a failing writer instead of chmod
        from judderlab.atomic import write_text_atomic

        ro = tmp_path / "ro"
        ro.write_text("a file where a folder must be")
        status, _, err = _run(["simulate", str(MODEL), "--out", str(ro / "r.csv")], capsys)
        assert status == 2 and str(ro) in err
        return
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        status, _, err = _run(["simulate", str(MODEL), "--out", str(ro / "r.csv")], capsys)
        assert status == 2
        assert "permission denied" in err
    finally:
        ro.chmod(0o755)


# --- case 17 (part): deep TOML recursion ---------------------------------------------------------
def test_deeply_nested_toml_is_a_clear_error(tmp_path, capsys):
    depth = 3000
    m = tmp_path / "deep.toml"
    m.write_text("x = " + "{a = " * depth + "1" + "}" * depth + "\n")
    status, _, err = _run(["bench", str(m)], capsys)
    assert status == 2
    assert "deep.toml" in err


def test_toml_with_a_byte_order_mark_is_read(tmp_path):
    from judderlab.tomlfile import read_toml

    m = tmp_path / "bom.toml"
    m.write_bytes(b"\xef\xbb\xbf" + F8.read_bytes())
    assert read_toml(m, "material")["name"] == "F8"


def test_bidi_override_in_a_material_name_reaches_the_report_escaped(tmp_path, capsys):
    text = F8.read_text(encoding="utf-8").replace('name = "F8"', 'name = "F8\\u202eevil\\u001b[2J"', 1)
    m = tmp_path / "evil.toml"
    m.write_text(text, encoding="utf-8")
    status = main(["-q", "report", str(m), "--no-bench", "--out", str(tmp_path / "R")])
    err = capsys.readouterr().err
    assert status == 0, err
    page = (tmp_path / "R" / "report.html").read_text(encoding="utf-8")
    assert "\u202e" not in page and "\x1b" not in page
    assert "F8\\u202eevil\\x1b[2J" in page


# --- case 16: damaged programme chunks are recomputed ------------------------------------------
def test_damaged_programme_chunks_are_recomputed_to_the_same_numbers(tmp_path, capsys):
    import numpy as np

    out = tmp_path / "prog"
    argv = ["-q", "programme", str(F8), "-n", "30", "--chunk-size", "10", "--json", "--out", str(out)]
    status, first, err = _run(argv, capsys)
    assert status == 0, err
    chunks = sorted((out / "chunks").glob("*.npz"))
    assert len(chunks) >= 3
    stages = (out / "stages.json").read_text()
    chunks[0].write_bytes(chunks[0].read_bytes()[:100])  # truncated: BadZipFile
    with open(chunks[1], "wb") as fh:  # a valid archive with the wrong keys
        np.savez(fh, wrong=np.zeros(3))
    chunks[2].unlink()
    chunks[2].mkdir()  # a folder in its place
    status, again, err = _run(argv + ["--overwrite"], capsys)
    assert status == 0, err
    meta = json.loads(again)["metadata"]
    assert meta["chunks_computed"] == 3 and meta["chunks_reused"] == len(chunks) - 3
    assert (out / "stages.json").read_text() == stages  # the same numbers (seeded)


def test_a_finished_programme_run_is_not_replaced_without_overwrite(tmp_path, capsys):
    out = tmp_path / "prog"
    argv = ["-q", "programme", str(F8), "-n", "30", "--out", str(out)]
    assert _run(argv, capsys)[0] == 0
    status, _, err = _run(argv, capsys)
    assert status == 2 and "exists; pass --overwrite" in err


# --- case 14: Dask peers that never answer, schedulers without workers ------------------------
def test_a_listener_that_never_answers_is_given_up_with_a_message(tmp_path, capsys, monkeypatch):
    import socket

    from judderlab.scaleout import backend

    # the mechanism, not the shipped 25 s: a 3 s deadline is given up at 3 s just the same
    monkeypatch.setattr(backend, "HANDSHAKE_DEADLINE_S", 3.0)

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    port = server.getsockname()[1]
    held = []

    def accept():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            held.append(conn)  # accepted, never answered

    threading.Thread(target=accept, daemon=True).start()
    try:
        t0 = time.perf_counter()
        status, _, err = _run(["-q", "programme", str(F8), "-n", "30", "--scheduler", f"tcp://127.0.0.1:{port}"],
                              capsys)
        elapsed = time.perf_counter() - t0
    finally:
        server.close()
        for c in held:
            c.close()
    assert status == 2
    assert f"--scheduler: cannot connect to the Dask scheduler tcp://127.0.0.1:{port}" in err
    # the deadline, plus the import of distributed and the programme's set-up (a few s on a
    # loaded machine); without the deadline the handshake waits forever
    assert elapsed < backend.HANDSHAKE_DEADLINE_S + 30.0
    assert f"no answer within {backend.HANDSHAKE_DEADLINE_S:g} s" in err


def _slow_task(x):
    time.sleep(0.3)
    return {"x": x}


class _FreezingProxy:
    """A TCP relay to a real scheduler that, once ``frozen`` is set, holds every byte: the
    scheduler seems to hang mid-run (the connection stays open, nothing is answered)."""

    def __init__(self, target):
        import socket

        self.target, self.frozen, self.socks = target, threading.Event(), []
        self.server = socket.socket()
        self.server.bind(("127.0.0.1", 0))
        self.server.listen(16)
        self.port = self.server.getsockname()[1]
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        import socket

        while True:
            try:
                c, _ = self.server.accept()
            except OSError:
                return
            u = socket.create_connection(self.target)
            self.socks += [c, u]
            for a, b in ((c, u), (u, c)):
                threading.Thread(target=self._pipe, args=(a, b), daemon=True).start()

    def _pipe(self, a, b):
        while True:
            try:
                data = a.recv(65536)
            except OSError:
                return
            if not data:
                return
            while self.frozen.is_set():
                time.sleep(0.05)
            try:
                b.sendall(data)
            except OSError:
                return

    def close(self):
        self.frozen.clear()
        self.server.close()
        for sock in self.socks:
            try:
                sock.close()
            except OSError:
                pass


def test_a_scheduler_that_hangs_mid_run_is_given_up_within_its_bound(monkeypatch):
    # After the first result the relay holds everything: before, the run waited forever on
    # the remaining futures. Now each POLL_S without a finished task asks the scheduler a
    # question, and no answer within LIVENESS_S ends the run with a ModelError (exit 2 on the
    # command line). Shortened here to POLL_S = 2 s, LIVENESS_S = 4 s, CLOSE_S = 3 s: the
    # bound is then 2 + 4 + 3 (closing) = 9 s; 30 s allows for a loaded machine.
    distributed = pytest.importorskip("distributed")
    from judderlab.errors import ModelError
    from judderlab.scaleout import backend

    monkeypatch.setattr(backend, "POLL_S", 2.0)
    monkeypatch.setattr(backend, "LIVENESS_S", 4.0)
    monkeypatch.setattr(backend, "CLOSE_S", 3.0)
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                                       host="127.0.0.1", dashboard_address=":0", silence_logs=40)
    host, port = cluster.scheduler_address.rsplit("/", 1)[1].rsplit(":", 1)
    proxy = _FreezingProxy((host, int(port)))
    try:
        t0 = time.perf_counter()
        with pytest.raises(ModelError, match=r"stopped answering during the run .* (\d) of 8 tasks had finished") \
                as info:
            backend.run_tasks(_slow_task, list(range(8)), scheduler=f"tcp://127.0.0.1:{proxy.port}",
                              on_result=lambda i, r: proxy.frozen.set())
        elapsed = time.perf_counter() - t0
    finally:
        proxy.close()
        cluster.close()
    assert info.value.field == "--scheduler"
    import re

    assert 1 <= int(re.search(r"(\d) of 8 tasks", str(info.value)).group(1)) < 8  # the first result, then nothing
    assert elapsed < 30.0


def test_a_scheduler_without_workers_is_refused_within_its_wait(monkeypatch):
    # a scheduler with no worker accepted the tasks and waited forever; now WORKER_WAIT_S
    # (30 s, shortened to 3 s here) bounds the wait for the first worker
    distributed = pytest.importorskip("distributed")
    from judderlab.errors import ModelError
    from judderlab.scaleout import backend

    monkeypatch.setattr(backend, "WORKER_WAIT_S", 3.0)
    cluster = distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp", host="127.0.0.1",
                                       dashboard_address=":0", silence_logs=40)
    try:
        t0 = time.perf_counter()
        with pytest.raises(ModelError, match=r"has no workers \(none joined within 3 s\)") as info:
            backend.run_tasks(_slow_task, [1, 2], scheduler=cluster.scheduler_address)
        elapsed = time.perf_counter() - t0
    finally:
        cluster.close()
    assert info.value.field == "--scheduler"
    assert elapsed < 20.0  # 3 s of waiting plus the connection and the bounded close


def test_a_scheduler_address_of_an_unknown_protocol_is_refused(capsys):
    status, _, err = _run(["-q", "programme", str(F8), "-n", "30", "--scheduler", "http://127.0.0.1:8787"], capsys)
    assert status == 2
    assert "known protocols: tcp" in err


def test_a_crash_of_the_mdf_reader_becomes_an_input_error():
    # a fuzzed MDF4 file made asammdf's compiled code segfault; the reading runs in a child
    import signal as _signal

    from judderlab.errors import InputFileError
    from judderlab.io.mdf4 import _isolated

    import multiprocessing

    if "forkserver" not in multiprocessing.get_all_start_methods():
        pytest.skip("no forkserver: the MDF reader runs in-process here")
    # the child runs function(file, *args): raise_signal(SIGSEGV) is a crash like asammdf's
    with pytest.raises(InputFileError, match=r"the MDF reader crashed on it: signal 11"):
        _isolated(_signal.raise_signal, _signal.SIGSEGV)
    assert _isolated(max, 3, 4) == 4


def test_invalid_utf8_after_the_header_of_a_csv_is_an_input_error(tmp_path):
    from judderlab.errors import InputFileError
    from judderlab.io import read_csv

    f = tmp_path / "bad.csv"
    f.write_bytes(b"time,torque\ns,N*m\n0.0,1.0\n0.1,\x802.0\n")
    with pytest.raises(InputFileError, match="not a UTF-8 text file"):
        read_csv(f)


# --- case 9, 12, 17: impossible values refused at the boundary -----------------------------------
def _model_with(tmp_path, old, new, name="m.toml"):
    text = MODEL.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


@pytest.mark.parametrize("old, new, fragment", [
    ("friction = 0.35", "friction = -5.0", "components.clutch.friction: expected a dimensionless number > 0"),
    ('outer_radius = "100 mm"        # standard facing 200 mm / 134 mm diameter\ninner_radius = "67 mm"',
     "outer_radius = 95\ninner_radius = 60", "outer_radius = 95 m is not a clutch's or a brake's"),
])
def test_simulate_refuses_physically_impossible_clutches(tmp_path, capsys, old, new, fragment):
    model = _model_with(tmp_path, old, new)
    status, _, err = _run(["simulate", str(model), "--out", str(tmp_path / "r.csv")], capsys)
    assert status == 2
    assert fragment in err


def test_a_stiffness_without_an_angle_in_its_unit_is_refused():
    from judderlab.errors import UnitError
    from judderlab.units import to_si

    with pytest.raises(UnitError, match="has no angle in its unit"):
        to_si("600 N*m", "rotational_stiffness")
    assert to_si("600 N*m/rad", "rotational_stiffness") == pytest.approx(600.0, rel=1e-12)
    assert to_si("0.033 N*m*s/rad", "rotational_damping") == pytest.approx(0.033, rel=1e-12)


@pytest.mark.parametrize("law, fragment", [
    ("linear(mu0=1e308, slope=-1e308)", "linear.mu0 must stay within +-1e+06"),
    ("polynomial(coefficients=[0.4" + ", 0.0" * 100 + "])", "101 coefficients, above the bound of 64"),
])
def test_absurd_friction_laws_are_refused(capsys, law, fragment):
    status, _, err = _run(["stability", "--preset", "bench", "--law", law], capsys)
    assert status == 2
    assert fragment in err


@pytest.mark.parametrize("old, new, fragment", [
    ('clamp_load = "4300 N"', "clamp_load = 1e308", "vehicle.clamp_load: expected a value within +-1e+12"),
])
def test_absurd_vehicle_values_are_refused(tmp_path, capsys, old, new, fragment):
    vehicle = REPO / "examples" / "vehicles" / "c180_launch.toml"
    text = vehicle.read_text(encoding="utf-8")
    assert old in text
    v = tmp_path / "v.toml"
    v.write_text(text.replace(old, new, 1), encoding="utf-8")
    status, _, err = _run(["modes", str(v), "--law", LAW], capsys)
    assert status == 2
    assert fragment in err


# Possible but implausible for a clutch: the run goes on, with one warning per value on stderr
# naming the file, the field, the value and the plausible range (judderlab.plausibility).
@pytest.mark.parametrize("old, new, field, shown", [
    ("friction = 0.35", "friction = 1.2", "components.clutch.friction",
     "the largest friction coefficient over 0-30 m/s slip = 1.2 is implausible"),
    ('outer_radius = "100 mm"        # standard facing 200 mm / 134 mm diameter\ninner_radius = "67 mm"',
     'outer_radius = "1.5 m"\ninner_radius = "1.2 m"', "components.clutch.mean_radius",
     "r_m = 1.35556 m is implausible"),  # Eq. (3.14): (2/3)(1.5^3 - 1.2^3)/(1.5^2 - 1.2^2) = 1.35556
    ('J = "2.0 kg*m^2"', 'J = "2e6 kg*m^2"', "components.flywheel.J", "J = 2e+06 kg*m^2 is implausible"),
    ("surfaces = 2", "surfaces = 200", "components.clutch.surfaces", "surfaces = 200 is implausible"),
])
def test_implausible_model_values_are_warned_with_file_field_and_range(tmp_path, old, new, field, shown):
    from judderlab.drivetrain.modelfile import load_model
    from judderlab.errors import JudderlabWarning

    model = _model_with(tmp_path, old, new)
    with pytest.warns(JudderlabWarning) as record:
        loaded = load_model(model)  # not an error: the model is returned
    assert loaded.network is not None
    texts = [str(w.message) for w in record if issubclass(w.category, JudderlabWarning)]
    assert len(texts) == 1, texts  # only the changed value
    assert texts[0].startswith(f"{model}: {field}: ") and shown in texts[0] and "plausible" in texts[0]


def test_an_implausible_vehicle_value_is_warned_on_stderr_and_the_command_runs(tmp_path, capsys):
    vehicle = REPO / "examples" / "vehicles" / "c180_launch.toml"
    text = vehicle.read_text(encoding="utf-8")
    assert 'clamp_load = "4300 N"' in text
    v = tmp_path / "v.toml"
    v.write_text(text.replace('clamp_load = "4300 N"', 'clamp_load = "400 kN"', 1), encoding="utf-8")
    status, _, err = _run(["modes", str(v), "--law", LAW], capsys)
    assert status == 0, err
    assert f"warning: {v}: vehicle.clamp_load: clamp_load = 400000 N is implausible" in err
    assert "plausible clamp load: 100 to 100000 N" in err


def test_the_plausible_ranges_warn_outside_only_and_pass_every_shipped_model_and_vehicle(recwarn):
    import warnings

    from judderlab.drivetrain.modelfile import load_model
    from judderlab.errors import JudderlabWarning
    from judderlab.plausibility import PLAUSIBLE, check_value
    from judderlab.vehicle.preset import c180, c180_thesis_sim, load_vehicle

    for kind, row in PLAUSIBLE.items():  # the bounds themselves are plausible; 10 % beyond is not
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert check_value(kind, row.low) and check_value(kind, row.high)
        with pytest.warns(JudderlabWarning, match=kind):
            assert not check_value(kind, row.high * 1.1 + 1e-9, field="x.y")
    assert check_value("gear ratio", -13.0)  # a reversing gear: by magnitude
    assert check_value("inertia", float("nan"))  # left to the validation that refuses it
    recwarn.clear()
    for path in sorted((REPO / "examples").glob("*.toml")):
        load_model(path)
    for path in sorted((REPO / "examples" / "vehicles").glob("*.toml")):
        load_vehicle(path)
    c180(), c180_thesis_sim()  # the shipped presets, read from their data files
    from judderlab.friction.materials import load_material, shipped_material_paths

    for path in shipped_material_paths():
        load_material(path)
    assert [str(w.message) for w in recwarn if issubclass(w.category, JudderlabWarning)] == []


@pytest.mark.parametrize("old, new, field, shown", [
    ("mu0 = 0.43", "mu0 = 4.3", "conditions.60C", "the largest friction coefficient over 0-30 m/s slip = 4.3"),
    ('temperature = "60 degC"', 'temperature = "6000 degC"', "conditions.60C.temperature", "temperature = 6000 degC"),
])
def test_an_implausible_material_condition_is_warned_with_file_and_field(tmp_path, old, new, field, shown):
    from judderlab.errors import JudderlabWarning
    from judderlab.friction.materials import load_material

    text = (REPO / "src" / "judderlab" / "friction" / "data" / "gregori2010_F8.toml").read_text(encoding="utf-8")
    block = text[text.index("[conditions.60C]"):]
    block = block[:block.index("\n[", 1)]
    assert old in block, block
    path = tmp_path / "m.toml"
    path.write_text(text.replace(block, block.replace(old, new, 1)), encoding="utf-8")
    with pytest.warns(JudderlabWarning) as record:
        load_material(path)  # not an error: the material is returned
    texts = [str(w.message) for w in record if issubclass(w.category, JudderlabWarning)]
    assert len(texts) == 1, texts
    assert texts[0].startswith(f"{path}: {field}: ") and shown in texts[0] and "plausible" in texts[0]


def test_an_implausible_law_on_the_command_line_is_warned_naming_the_flag(capsys):
    status, _, err = _run(["modes", "--preset", "c180", "--law", "linear(mu0=3.0, slope=-0.0015)"], capsys)
    assert status == 0, err
    assert "warning: --law: the largest friction coefficient over 0-30 m/s slip = 3 is implausible" in err


def test_a_whole_number_count_above_its_bound_is_refused(tmp_path, capsys):
    vehicle = REPO / "examples" / "vehicles" / "c180_launch.toml"
    text = vehicle.read_text(encoding="utf-8")
    assert "\nhalf_shaft_count = " in text
    import re as _re

    v = tmp_path / "v.toml"
    v.write_text(_re.sub(r"\nhalf_shaft_count = [^\n]*", "\nhalf_shaft_count = 1e12", text, count=1), encoding="utf-8")
    status, _, err = _run(["modes", str(v), "--law", LAW], capsys)
    assert status == 2
    assert "vehicle.half_shaft_count: expected a whole number <= 1,000" in err


# --- case 7: a truncated TDMS file is refused, not silently short ---------------------------
def test_a_truncated_tdms_record_is_refused(tmp_path, capsys):
    rec = tmp_path / "r.tdms"
    assert main(["-q", "dyno-synth", "--material", str(F8), "-n", "2", "--out", str(rec)]) == 0
    capsys.readouterr()
    cut = tmp_path / "cut.tdms"
    cut.write_bytes(rec.read_bytes()[:-200])  # 200 bytes short of the last segment's data
    status, _, err = _run(["identify", str(cut), "--out", str(tmp_path / "o.toml")], capsys)
    assert status == 2
    assert "cut.tdms: truncated or damaged TDMS file" in err
    assert "nptdms" not in err.split("error:")[0]  # no stray log line before the message
    assert not (tmp_path / "o.toml").exists()


# --- case 6, 8, 20: identify refuses merged labels and repeated records ----------------------
@pytest.fixture(scope="module")
def dyno_csv(tmp_path_factory):
    d = tmp_path_factory.mktemp("dyno")
    assert main(["-q", "dyno-synth", "--material", str(F8), "--condition", "60C", "-n", "3",
                 "--out", str(d / "F8.csv")]) == 0
    return d / "F8.csv"


def _relabelled(src: Path, dst: Path, first: str, second: str) -> Path:
    import csv as _csv

    rows = list(_csv.reader(src.open(newline="")))
    col = rows[0].index("condition")
    body = rows[2:]
    for k, r in enumerate(body):
        r[col] = first if k < len(body) // 2 else second
    with dst.open("w", newline="") as fh:
        _csv.writer(fh).writerows(rows[:2] + body)
    return dst


def test_labels_that_become_one_condition_name_are_refused(tmp_path, capsys, dyno_csv):
    rec = _relabelled(dyno_csv, tmp_path / "labels.csv", "hot a", "hot-a")
    status, _, err = _run(["-q", "identify", str(rec), "--out", str(tmp_path / "o.toml")], capsys)
    assert status == 2
    assert "labels.csv: condition: the condition labels 'hot a' and 'hot-a' both become" in err
    assert not (tmp_path / "o.toml").exists()


def test_a_label_without_a_condition_name_names_the_file(tmp_path, capsys, dyno_csv):
    rec = _relabelled(dyno_csv, tmp_path / "cjk.csv", "高温", "高温")
    status, _, err = _run(["-q", "identify", str(rec), "--out", str(tmp_path / "o.toml")], capsys)
    assert status == 2
    assert "cjk.csv: condition: condition label '高温' cannot be turned into a condition name" in err


def test_the_same_record_given_twice_is_refused(tmp_path, capsys, dyno_csv):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    for d in ("a", "b"):
        (tmp_path / d / "F8.csv").write_bytes(dyno_csv.read_bytes())
    for argv in ([str(dyno_csv), str(dyno_csv)], [str(tmp_path / "a" / "F8.csv"), str(tmp_path / "b" / "F8.csv")]):
        status, _, err = _run(["-q", "identify", *argv, "--out", str(tmp_path / "o.toml")], capsys)
        assert status == 2
        assert "its engagements would be counted twice" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "b"]


def test_records_of_one_name_in_two_folders_get_their_own_tables(tmp_path, capsys, dyno_csv):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "F8.csv").write_bytes(dyno_csv.read_bytes())
    assert main(["-q", "dyno-synth", "--material", str(F8), "--condition", "250C", "-n", "3",
                 "--out", str(tmp_path / "b" / "F8.csv")]) == 0
    status, _, err = _run(["-q", "identify", str(tmp_path / "a" / "F8.csv"), str(tmp_path / "b" / "F8.csv"),
                           "--json", "--out", str(tmp_path / "o.toml")], capsys)
    assert status == 0, err
    assert (tmp_path / "o_engagements_F8_1.csv").is_file() and (tmp_path / "o_engagements_F8_2.csv").is_file()


# --- case 10: a channel name that states a unit --------------------------------------------------
def test_a_unitless_channel_named_for_rpm_is_read_in_rpm(tmp_path, recwarn):
    from judderlab.io import read_csv

    f = tmp_path / "r.csv"
    f.write_text("time,motor_speed_rpm,disc_speed,torque\n0.0,1500,0,1\n0.1,1500,10,1\n")
    record, meta = read_csv(f)
    assert record.motor_speed[0] == pytest.approx(1500 * 2 * 3.141592653589793 / 60, rel=1e-12)
    assert meta["units"]["motor_speed"] == "rpm"
    # disc_speed and torque have no unit and no unit in the name: SI, and warned
    assert sorted(meta["units_assumed_si"]) == ["disc_speed", "time", "torque"]
    assert any("disc_speed: no unit given; read as SI" in str(w.message) for w in recwarn)


def test_a_channel_name_stating_a_unit_of_another_dimension_is_refused(tmp_path):
    from judderlab.errors import InputFileError
    from judderlab.io import read_csv

    f = tmp_path / "r.csv"
    f.write_text("time,motor_speed,disc_speed,torque_rpm\n0.0,1,0,1\n0.1,1,1,1\n")
    with pytest.raises(InputFileError, match="torque_rpm: the channel name states the unit 'rpm'"):
        read_csv(f, channel_map={"torque_rpm": "torque"})


def test_cli_prints_judderlab_warnings_without_source_paths(tmp_path, capsys):
    from judderlab.cli import _warning_printer
    from judderlab.errors import JudderlabWarning

    show = _warning_printer(debug=False)
    show(JudderlabWarning("x.csv: torque: no unit given"), JudderlabWarning, "/site-packages/a.py", 3)
    show(RuntimeWarning("overflow encountered"), RuntimeWarning, "/site-packages/numpy/x.py", 9)
    err = capsys.readouterr().err
    assert err == "warning: x.csv: torque: no unit given\n"


# --- case 4: no install paths in the report -------------------------------------------------------
def test_the_report_names_shipped_data_by_package_relative_names(tmp_path, capsys):
    status = main(["-q", "report", "--no-bench", "--out", str(tmp_path / "R")])
    assert status == 0, capsys.readouterr().err
    page = (tmp_path / "R" / "report.html").read_text(encoding="utf-8")
    assert "judderlab/friction/data/gregori2010_F8.toml" in page
    assert str(PACKAGE) not in page  # the install path the user never typed


# --- case 20: messages -----------------------------------------------------------------------
def test_a_cr_only_csv_is_named_as_such(tmp_path):
    from judderlab.errors import InputFileError
    from judderlab.io import read_csv

    f = tmp_path / "cr.csv"
    f.write_bytes(b"time,motor_speed,disc_speed,torque\rs,rad/s,rad/s,N*m\r0,1,0,1\r0.1,1,1,1\r")
    with pytest.raises(InputFileError, match="CR-only line endings"):
        read_csv(f)
    crlf = tmp_path / "crlf.csv"
    crlf.write_bytes(f.read_bytes().replace(b"\r", b"\r\n"))
    record, _ = read_csv(crlf)
    assert len(record) == 2


def test_a_table_signal_above_its_bound_is_refused_with_a_short_message(tmp_path, capsys):
    n = 100_001
    old = 'normal_force = { type = "ramp", height = "1800 N", duration = "50 ms" }'
    table = ('normal_force = { type = "table", times = [' + ", ".join(f"{k * 1e-5:.5f}" for k in range(n))
             + "], values = [" + ", ".join("1800" for _ in range(n)) + "] }")
    model = _model_with(tmp_path, old, table)
    status, _, err = _run(["simulate", str(model), "--out", str(tmp_path / "r.csv")], capsys)
    assert status == 2
    assert "normal_force.times: expected at most 100,000 entries, got 100,001" in err
    assert len(err) < 2000  # the values are not echoed back


def test_the_host_platform_is_in_the_report_only_when_asked(tmp_path, capsys):
    import platform

    assert main(["-q", "report", "--no-bench", "--out", str(tmp_path / "R")]) == 0
    assert platform.platform() not in (tmp_path / "R" / "report.html").read_text(encoding="utf-8")
    assert main(["-q", "report", "--no-bench", "--provenance", "full", "--out", str(tmp_path / "F")]) == 0
    assert platform.platform() in (tmp_path / "F" / "report.html").read_text(encoding="utf-8")
    assert main(["-q", "report", "--no-bench", "--provenance", "everything", "--out", str(tmp_path / "X")]) == 2
    capsys.readouterr()
