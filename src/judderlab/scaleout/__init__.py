"""Scale-out: run a batch of independent tasks in-process or on a Dask cluster.

The same call runs in-process by default, on a local Dask cluster (``workers=N``:
processes on the loopback interface) or on an existing one (``scheduler="tcp://HOST:PORT"``);
results come back in task order and are bit-for-bit the same on every backend (each task
is a pure function of its payload). Finished tasks can be written to a directory
(:class:`ChunkStore`, atomic ``.npz`` files keyed by a hash of the payload) and are reused
when a run is repeated or resumed. dask is imported only when a cluster is used.

:func:`run_bench_tasks` is the virtual bench's batch API (``run_bench``) on these
backends; :mod:`judderlab.programme` runs its engagement chunks on :func:`run_tasks`.
"""

from judderlab.scaleout.backend import chunk_bounds, chunk_seeds, dask_client, run_tasks
from judderlab.scaleout.bench import run_bench_tasks
from judderlab.scaleout.store import ChunkStore, payload_key

__all__ = ["ChunkStore", "chunk_bounds", "chunk_seeds", "dask_client", "payload_key", "run_bench_tasks",
           "run_tasks"]
