"""The in-process pipelines' scheduling (programme._ahead.Ahead): which stage of which chunk is
started when, for the bench programme's one stage (runner._Ahead) and the launch Monte
Carlo's two (montecarlo._Ahead).

The stages here submit nothing to threads: each records its start and returns a future
that is already done, so the order of the starts is exact and checked as a whole list.
The expected orders are those the two pipelines had before they shared this class
(runner: the chunk and the next one wanted; montecarlo: the chunk's and the next one's
engine run, each after its set-up, then the set-up of the one after).
"""

import pytest

from judderlab.programme._ahead import Ahead


class Lazy:
    """A future computed when its result is asked for (as a stage's run on its own thread
    asks for the previous stage's result only when it runs)."""

    def __init__(self, compute):
        self.compute, self.cancelled = compute, False

    def result(self):
        return self.compute()

    def cancel(self):
        self.cancelled = True
        return True


class Recorder:
    def __init__(self, stages, fail=None):
        self.log = []
        self.stages = [self._stage(s) for s in range(stages)]
        self.fail = fail  # (stage, chunk) whose future holds an error

    def _stage(self, s):
        def submit(payload, previous, **kwargs):
            self.log.append((s, payload, kwargs))

            def compute():
                if self.fail == (s, payload):
                    raise RuntimeError(f"stage {s} of chunk {payload} failed")
                return s, payload, None if previous is None else previous.result()

            return Lazy(compute)

        return submit


class Pool:
    def __init__(self, name, closed):
        self.name, self.closed = name, closed

    def shutdown(self, wait):
        assert wait
        self.closed.append(self.name)


def _ahead(n, stages, wanted=None, **kwargs):
    rec = Recorder(stages, fail=kwargs.pop("fail", None))
    payloads = list(range(n))  # ints as payloads: found by identity (small ints are one object each)
    closed = []
    ahead = Ahead(payloads, wanted, rec.stages, (Pool("a", closed), Pool("b", closed)), **kwargs)
    return ahead, rec, closed


def test_one_stage_starts_the_chunk_and_the_next():
    ahead, rec, _ = _ahead(4, 1)
    starts = []
    for i in range(4):
        assert ahead(i) == (0, i, None)
        starts.append([c for _, c, _ in rec.log])
    assert starts == [[0, 1], [0, 1, 2], [0, 1, 2, 3], [0, 1, 2, 3]]
    assert ahead.futures == [{}]  # each chunk's future dropped once returned


def test_two_stages_start_the_next_engine_run_and_the_set_up_after():
    ahead, rec, _ = _ahead(5, 2)
    per_call = []
    for i in range(5):
        before = len(rec.log)
        assert ahead(i) == (1, i, (0, i, None))  # the engine run of the chunk's own set-up
        per_call.append([(s, c) for s, c, _ in rec.log[before:]])
    assert per_call == [[(0, 0), (1, 0), (0, 1), (1, 1), (0, 2)],
                        [(1, 2), (0, 3)],
                        [(1, 3), (0, 4)],
                        [(1, 4)],
                        []]
    assert ahead.futures == [{}, {}]


def test_chunks_not_wanted_are_never_started_ahead_but_computed_when_asked():
    ahead, rec, _ = _ahead(6, 2, wanted=[0, 2, 3, 5])
    ahead(0)
    assert [(s, c) for s, c, _ in rec.log] == [(0, 0), (1, 0), (0, 2), (1, 2), (0, 3)]
    rec.log.clear()
    assert ahead(1) == (1, 1, (0, 1, None))  # a reused chunk asked for after all
    assert [(s, c) for s, c, _ in rec.log] == [(0, 1), (1, 1)]  # chunks 2 and 3 were started already
    rec.log.clear()
    ahead(2)
    assert [(s, c) for s, c, _ in rec.log] == [(1, 3), (0, 5)]  # chunk 4 skipped


def test_the_calls_keywords_reach_every_stage_it_starts_and_started_is_called_once():
    calls = []
    ahead, rec, _ = _ahead(3, 1, started=lambda: calls.append(len(rec.log)))
    ahead(0, threads=2)
    ahead(1, threads=2)
    assert calls == [2]  # once, after the first chunks were started
    assert [kw for _, _, kw in rec.log] == [{"threads": 2}] * 3


def test_an_error_is_raised_at_its_chunk_and_close_shuts_the_executors_in_order():
    ahead, rec, closed = _ahead(4, 2, fail=(0, 2))
    assert ahead(0) == (1, 0, (0, 0, None))
    assert ahead(1) == (1, 1, (0, 1, None))  # chunk 2's engine run started: chunk 1 is not its error
    with pytest.raises(RuntimeError, match="stage 0 of chunk 2 failed"):
        ahead(2)
    ahead.close()
    assert closed == ["a", "b"]


def test_close_cancels_what_was_started_ahead_and_not_asked_for():
    ahead, rec, closed = _ahead(5, 2)
    ahead(0)
    left = [f for futures in ahead.futures for f in futures.values()]
    assert len(left) == 3  # chunk 1's set-up and engine run, chunk 2's set-up
    ahead.close()
    assert all(f.cancelled for f in left) and closed == ["a", "b"]
