"""Running a programme on the virtual bench (programme.runner): R, verdicts, chunking, resume."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from judderlab.cli import main
from judderlab.friction.materials import parse_material, shipped_material_paths
from judderlab.programme import parse_programme, run_programme, runner

# gradient positive when cold, negative when hot (the thesis's "hot judder", thesis ch. 4 and ch. 6)
HOT_JUDDER = parse_material({"name": "hot-judder", "conditions": {
    "60C": {"law": "linear", "mu0": 0.42, "gradient": 0.004},
    "150C": {"law": "linear", "mu0": 0.43, "gradient": -0.002},
    "250C": {"law": "linear", "mu0": 0.40, "gradient": -0.006},
}})
FACTOR = 2 * 1800.0 * 0.0845**2  # i F_n r_m^2 of the thesis bench [N m^2]


def _programme(n=12, **extra):
    stages = [{"speed": f"{rpm} rpm", "temperature": f"{t} degC", "engagements": n, "pause": "1 s"}
              for t in (60, 150, 250) for rpm in (200, 800)]
    return parse_programme({"stages": stages, "seed": 11, "scatter": {"mu0": 0.01, "gradient": "0.001 s/m"},
                            "bench": {"chunk_size": 25}, **extra})


def test_judder_share_rises_in_the_hot_stages():
    result = run_programme(HOT_JUDDER, _programme(n=40))
    share = result.share_judder_prone()
    by_t = {t: np.mean([s.share_judder_prone for s in result.stages if s.target_degC == t]) for t in (60, 150, 250)}
    # cold: mu' = +0.004 (R_lin = -0.10) never judders; 150 degC: R_lin = +0.05 +- 0.026
    # (scatter 0.001 s/m) gives a share well below one half; 250 degC: R_lin = +0.15 is
    # judder-prone for nearly every engagement
    assert by_t[60] == 0.0
    assert 0.0 < by_t[150] < 0.5 < by_t[250]
    assert share.shape == (6,)
    medians = [s.R_median_Nms for s in result.stages]
    assert medians[0] < medians[2] < medians[4] and medians[1] < medians[3] < medians[5]


def test_R_per_engagement_is_the_linearised_value_of_its_law():
    result = run_programme(HOT_JUDDER, _programme(n=10))
    e = result.engagements
    # independent prediction from the engagement's own gradient: R = -i F_n r_m^2 mu';
    # the bench measures it within 1e-7 N m s/rad at dt = 1 ms / 10 ms sampling (BENCHMARKS.md);
    # the tolerance is the scatter-free estimator bound at the coarsest step a file may set
    np.testing.assert_allclose(e["R_Nms"], -FACTOR * e["dmu_dv_s_m"], rtol=0, atol=2e-4)
    assert np.array_equal(e["verdict"] == 1, e["R_Nms"] >= 0.10)
    # the gradient follows the map at the plate temperature (linear in T between conditions)
    T = e["plate_degC"]
    mean = np.interp(T, [60, 150, 250], [0.004, -0.002, -0.006])
    assert np.abs(e["dmu_dv_s_m"] - mean).max() < 5 * 0.001  # 5 sigma of the scatter
    assert result.metadata["engagements"] == 60 and result.metadata["judderlab"]


def test_chunking_never_changes_the_numbers():
    a = run_programme(HOT_JUDDER, _programme(n=6), chunk_size=36)
    b = run_programme(HOT_JUDDER, _programme(n=6), chunk_size=7)
    assert a.metadata["chunks"] == 1 and b.metadata["chunks"] == 6
    for key in ("R_Nms", "R_lin_Nms", "plate_degC", "energy_J", "verdict"):
        np.testing.assert_array_equal(a.engagements[key], b.engagements[key])


def test_seed_changes_the_scatter_only():
    a = run_programme(HOT_JUDDER, _programme(n=5), seed=1)
    b = run_programme(HOT_JUDDER, _programme(n=5), seed=2)
    assert not np.array_equal(a.engagements["R_Nms"], b.engagements["R_Nms"])
    assert np.abs(a.engagements["R_Nms"] - b.engagements["R_Nms"]).max() < 10 * FACTOR * 0.001


def test_interrupted_run_resumes_without_redoing_finished_chunks(tmp_path, monkeypatch):
    calls = []
    real = runner.compute_chunk

    def counting(payload, threads=None, **kwargs):
        calls.append(payload.start)
        return real(payload, threads=threads, **kwargs)

    monkeypatch.setattr(runner, "compute_chunk", counting)
    prog = _programme(n=10)  # 60 engagements in chunks of 25: 3 chunks

    class Interrupt(Exception):
        pass

    def stop_after_two(i, result):
        if len(calls) == 2:
            raise Interrupt

    # one thread: the chunks one after the other (with more, the next chunk starts while
    # one runs, and an interrupted run may have computed one chunk more than it kept)
    with pytest.raises(Interrupt):
        run_programme(HOT_JUDDER, prog, out=tmp_path, on_chunk=stop_after_two, threads=1)
    assert calls == [0, 25] and len(list((tmp_path / "chunks").glob("*.npz"))) == 2
    calls.clear()
    resumed = run_programme(HOT_JUDDER, prog, out=tmp_path)
    assert calls == [50]  # only the unfinished chunk is computed
    assert resumed.metadata["chunks_reused"] == 2 and resumed.metadata["chunks_computed"] == 1
    calls.clear()
    fresh = run_programme(HOT_JUDDER, prog)
    np.testing.assert_array_equal(resumed.engagements["R_Nms"], fresh.engagements["R_Nms"])
    # a different programme (another seed) never reuses those chunks
    calls.clear()
    run_programme(HOT_JUDDER, prog, out=tmp_path, seed=99)
    assert sorted(calls) == [0, 25, 50]  # two chunks at a time: in either order


def test_extrapolation_is_flagged():
    cold = parse_material({"name": "cold", "conditions": {
        "60C": {"law": "linear", "mu0": 0.42, "gradient": 0.004},
        "150C": {"law": "linear", "mu0": 0.43, "gradient": 0.0}}})
    with pytest.warns(UserWarning, match="outside the conditions' range 60 .. 150"):
        result = run_programme(cold, _programme(n=3))
    hot = [s for s in result.stages if s.target_degC == 250]
    assert all(s.clamped == s.engagements for s in hot)


def test_cli_programme_json_and_files(tmp_path, capsys):
    f6 = next(p for p in shipped_material_paths() if p.name.endswith("F6.toml"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        status = main(["programme", str(f6), "--engagements", "30", "--seed", "3", "--json", "--out",
                       str(tmp_path / "out")])
    assert status == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["stages"]) == 15 and data["metadata"]["seed"] == 3
    assert data["metadata"]["inputs"][0]["sha256"]
    for name in ("stages.csv", "stages.json", "engagements.csv", "run.json", "plots/stages.png", "plots/history.png"):
        assert (tmp_path / "out" / name).is_file()
    lines = (tmp_path / "out" / "engagements.csv").read_text().splitlines()
    assert len(lines) == 31 and lines[0].startswith("stage,speed_rpm")


def test_cli_bad_input_exits_2(tmp_path, capsys):
    bad = tmp_path / "p.toml"
    bad.write_text("[[stages]]\nspeed = 500\n", encoding="utf-8")
    f6 = next(p for p in shipped_material_paths() if p.name.endswith("F6.toml"))
    assert main(["programme", str(f6), "--programme", str(bad)]) == 2
    assert "p.toml: stages[0]: required key 'temperature'" in capsys.readouterr().err
    assert main(["programme", str(f6), "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]) == 2


def test_the_streamed_engagement_table_is_the_whole_one_and_keep_holds_the_summary():
    # the table given to the sink chunk by chunk (chunks of 7, out of order for none) is
    # the text the whole result writes, to the byte; a result keeping the summary columns
    # has the same stages and the same values in those columns
    import io

    from judderlab.programme.result import SUMMARY_KEYS, EngagementCsvWriter

    whole = run_programme(HOT_JUDDER, _programme(n=6), chunk_size=36)
    buf = io.StringIO()
    writer = EngagementCsvWriter(buf, [s.name for s in _programme().stages])
    part = run_programme(HOT_JUDDER, _programme(n=6), chunk_size=7, keep=SUMMARY_KEYS, engagement_sink=writer.write)
    assert buf.getvalue() == whole.engagement_csv_text()
    assert set(part.engagements) == set(SUMMARY_KEYS) and len(whole.engagements) > len(SUMMARY_KEYS)
    for key in SUMMARY_KEYS:
        np.testing.assert_array_equal(part.engagements[key], whole.engagements[key])
    assert part.stage_records() == whole.stage_records()
    with pytest.raises(ValueError, match="streamed engagements_csv"):
        part.write("unused", plots=False)


def test_keep_without_a_sink_drops_the_other_inputs_and_holds_the_same_summary():
    # with keep and no sink run_programme drops the schedule's time and peak and the laws'
    # inputs (memory); the result holds the kept columns only, equal to the whole run's,
    # and a kept column made of a dropped input (time_h) is still made
    from judderlab.programme.result import SUMMARY_KEYS

    whole = run_programme(HOT_JUDDER, _programme(n=6), chunk_size=36)
    part = run_programme(HOT_JUDDER, _programme(n=6), chunk_size=7, keep=SUMMARY_KEYS)
    assert set(part.engagements) == set(SUMMARY_KEYS)
    for key in SUMMARY_KEYS:
        np.testing.assert_array_equal(part.engagements[key], whole.engagements[key])
    assert part.stage_records() == whole.stage_records()
    more = run_programme(HOT_JUDDER, _programme(n=6), keep=("time_h", "mu_op"))
    assert set(more.engagements) == set(SUMMARY_KEYS) | {"time_h", "mu_op"}
    for key in ("time_h", "mu_op"):
        np.testing.assert_array_equal(more.engagements[key], whole.engagements[key])


def test_chunks_flowing_on_one_pool_give_the_numbers_of_one_chunk_at_a_time(monkeypatch):
    """With two threads the next chunk starts while one runs (runner._Ahead): every column
    equals the one-thread run's (no pool, the chunks one after the other) to the bit."""
    started = []
    real = runner._Ahead

    def spy(*args, **kwargs):
        started.append(True)
        return real(*args, **kwargs)

    monkeypatch.setattr(runner, "_Ahead", spy)
    flowing = run_programme(HOT_JUDDER, _programme(n=10), chunk_size=9, threads=2)
    assert started  # the pool was used (7 chunks, 2 threads)
    one = run_programme(HOT_JUDDER, _programme(n=10), chunk_size=9, threads=1)
    assert len(started) == 1 and flowing.metadata["chunks"] == 7
    assert set(flowing.engagements) == set(one.engagements)
    for key, col in one.engagements.items():
        np.testing.assert_array_equal(flowing.engagements[key], col, err_msg=key)


def test_an_error_in_a_flowing_chunk_is_raised_and_its_threads_end(monkeypatch):
    import threading

    real = runner.compute_chunk

    def failing(payload, threads=None, **kwargs):
        if payload.start == 18:
            raise RuntimeError("chunk 2 failed")
        return real(payload, threads=threads, **kwargs)

    monkeypatch.setattr(runner, "compute_chunk", failing)
    before = threading.active_count()
    done = []
    with pytest.raises(RuntimeError, match="chunk 2 failed"):
        run_programme(HOT_JUDDER, _programme(n=10), chunk_size=9, threads=2, on_chunk=lambda i, r: done.append(i))
    assert done == [0, 1]  # the chunks before it were reported, in order
    assert threading.active_count() == before  # the pools were shut down


def test_flowing_chunks_skip_the_stored_ones(tmp_path, monkeypatch):
    calls = []
    real = runner.compute_chunk

    def counting(payload, threads=None, **kwargs):
        calls.append(payload.start)
        return real(payload, threads=threads, **kwargs)

    prog = _programme(n=10)  # 60 engagements, chunks of 25 starting at 0, 25, 50
    first = run_programme(HOT_JUDDER, prog, out=tmp_path, threads=2)
    stored = sorted((tmp_path / "chunks").glob("*.npz"))
    assert len(stored) == 3
    for path in stored[:2]:  # two chunks are lost (which: by their file names, hashes)
        path.unlink()
    monkeypatch.setattr(runner, "compute_chunk", counting)
    again = run_programme(HOT_JUDDER, prog, out=tmp_path, threads=2)
    assert len(calls) == len(set(calls)) == 2 and again.metadata["chunks_reused"] == 1  # only the lost ones
    np.testing.assert_array_equal(again.engagements["R_Nms"], first.engagements["R_Nms"])


def test_stage_conditions_from_label_counts_are_the_text_of_the_labels():
    # ProgrammeResult.build counts each stage's labels on their indices (label_counts); the
    # conditions text is the one np.unique of the label strings gives: names in string
    # order, then by count (ties kept in that order), a name listed twice counted once
    from judderlab.programme.result import stage_statistics

    table = ["60C", "150C", "60C..150C", "after-cooling-250C", "150C"]
    rng = np.random.default_rng(4)
    idx = rng.choice([0, 1, 2, 3, 4], size=400, p=[0.3, 0.1, 0.3, 0.2, 0.1])
    R = rng.uniform(0.0, 0.2, idx.size)
    verdict = (R >= 0.1).astype(np.int8)
    hist = np.bincount(idx, minlength=len(table))
    counts = {}
    for name, k in zip(table, hist.tolist()):
        counts[name] = counts.get(name, 0) + k
    by_text = stage_statistics(R, verdict, labels=np.asarray(table, dtype=object)[idx])
    by_count = stage_statistics(R, verdict, label_counts=counts)
    assert by_count == by_text and by_text["conditions"].count(";") == 3
    assert stage_statistics(R[:0], verdict[:0], label_counts={"60C": 0})["conditions"] == ""


def test_chunks_finishing_out_of_order_reach_the_sink_in_engagement_order(monkeypatch):
    # Dask reports the chunks as they finish, in any order (run_tasks' on_result): on_chunk
    # is called in that order, the sink in engagement order; the streamed table and the
    # result are the in-order run's, to the byte
    import io

    import judderlab.scaleout as scaleout
    from judderlab.programme.result import SUMMARY_KEYS, EngagementCsvWriter

    real = scaleout.run_tasks

    def reversed_finish(function, payloads, *, on_result=None, **kwargs):
        results, info = real(function, payloads, on_result=None, **kwargs)
        for i in reversed(range(len(results))):  # the last chunk first
            on_result(i, results[i])
        return results, info

    whole = run_programme(HOT_JUDDER, _programme(n=6), chunk_size=36)
    monkeypatch.setattr(scaleout, "run_tasks", reversed_finish)
    buf, seen = io.StringIO(), []
    writer = EngagementCsvWriter(buf, [s.name for s in _programme().stages])
    part = run_programme(HOT_JUDDER, _programme(n=6), chunk_size=7, keep=SUMMARY_KEYS, engagement_sink=writer.write,
                         on_chunk=lambda i, r: seen.append((i, sorted(r))))
    assert [i for i, _ in seen] == [5, 4, 3, 2, 1, 0]
    assert all("C_coupled" in keys for _, keys in seen)  # on_chunk gets the chunk whole, before the drop
    assert buf.getvalue() == whole.engagement_csv_text()
    assert set(part.engagements) == set(SUMMARY_KEYS)
    for key in SUMMARY_KEYS:
        np.testing.assert_array_equal(part.engagements[key], whole.engagements[key])
