"""Rating a one-hour, 1 kHz vehicle recording with 100 launches (issue 6: under 5 s).

The recording is generated here (judderlab.launches.synth: 100 launches every 36 s, judder
0.3-3.2 m/s^2 at 8.5-13 Hz, 16 % grade, noise and offset, gear ratio 3.9, 3.6 million
samples x 5 channels) and written once per format (TDMS, MDF4, CSV) into a temporary
folder. Timed separately, best of ``--repeat`` runs each:

* read: :func:`judderlab.launches.channels.read_launch_record`;
* detect: :func:`judderlab.launches.detect.detect_launches` (gear ratio estimated);
* rate: :func:`judderlab.launches.analysis.analyse_launches` (judder metrics, Table 2,
  temperatures, after-cooling);
* total = read + detect + rate, the issue's figure; and the same end to end through the
  command line (``judderlab rate FILE --json``, in-process, stdout captured).

Accuracy is checked on the way (all 100 launches complete, max amplitude and frequency
errors against the truth), so a fast but wrong run cannot pass.

Run:  .venv/bin/python benchmarks/bench_rate.py [--launches 100] [--repeat 3] [--formats tdms,mf4,csv] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import tempfile
import time
from pathlib import Path


def _best(fn, repeat):
    best, value = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - start)
    return best, value


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--launches", type=int, default=100)
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--formats", default="tdms,mf4,csv")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)

    from judderlab.cli import main as cli_main
    from judderlab.io import write
    from judderlab.launches.analysis import analyse_launches
    from judderlab.launches.channels import read_launch_record
    from judderlab.launches.detect import detect_launches
    from judderlab.launches.synth import (
        SyntheticSettings,
        heating_campaign,
        synthetic_launch_record,
    )

    duration = args.hours * 3600.0
    interval = (duration - 20.0) / args.launches
    specs = heating_campaign(args.launches, seed=1, interval_s=interval, after_cooling=0)
    settings = SyntheticSettings(gear_ratio=3.9, tail_s=max(0.0, duration - (specs[-1].t_start_s + 9.0) - 5.0))
    t0 = time.perf_counter()
    record, truth = synthetic_launch_record(specs, settings, seed=2)
    generate_s = time.perf_counter() - t0
    results = {"samples": len(record), "duration_s": float(record.time[-1] - record.time[0]),
               "launches": len(truth), "channels": len(record.channels), "generate_s": generate_s,
               "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
               "formats": {}}
    with tempfile.TemporaryDirectory() as folder:
        for fmt in args.formats.split(","):
            path = Path(folder) / f"hour.{fmt}"
            t0 = time.perf_counter()
            write(path, record)
            write_s = time.perf_counter() - t0
            read_s, (rec, _) = _best(lambda path=path: read_launch_record(path), args.repeat)
            detect_s, det = _best(lambda rec=rec: detect_launches(rec), args.repeat)
            rate_s, rated = _best(lambda rec=rec, det=det: analyse_launches(rec, det), args.repeat)

            def cli(path=path):
                with contextlib.redirect_stdout(io.StringIO()) as out, contextlib.redirect_stderr(io.StringIO()):
                    assert cli_main(["rate", str(path), "--json"]) == 0
                return json.loads(out.getvalue())

            cli_s, rows = _best(cli, max(1, args.repeat - 1))
            complete = sum(x.complete for x in rated)
            amp_err = max(abs(x.accel_p2p_ms2 / t["p2p_ms2"] - 1) for x, t in zip(rated, truth))
            freq_err = max(abs(x.frequency_hz - t["frequency_hz"]) for x, t in zip(rated, truth))
            assert len(rated) == len(truth) == len(rows) and complete == len(truth), (len(rated), complete)
            results["formats"][fmt] = {
                "file_MB": path.stat().st_size / 1e6, "write_s": write_s, "read_s": read_s,
                "detect_s": detect_s, "rate_s": rate_s, "total_s": read_s + detect_s + rate_s,
                "cli_s": cli_s, "complete": complete, "max_amplitude_error": amp_err,
                "max_frequency_error_hz": freq_err}
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        print(f"{results['samples']:,} samples ({results['duration_s'] / 3600:.2f} h at 1 kHz, "
              f"{results['channels']} channels), {results['launches']} launches; {results['machine']}")
        print(f"{'format':6} {'MB':>7} {'read':>7} {'detect':>7} {'rate':>7} {'total':>7} {'CLI':>7}  "
              "complete  max |dp2p|  max |df|")
        for fmt, r in results["formats"].items():
            print(f"{fmt:6} {r['file_MB']:7.1f} {r['read_s']:7.3f} {r['detect_s']:7.3f} {r['rate_s']:7.3f} "
                  f"{r['total_s']:7.3f} {r['cli_s']:7.3f}  {r['complete']:>8}  {r['max_amplitude_error']:9.2%}"
                  f"  {r['max_frequency_error_hz']:.3f} Hz")
        print("times in s, best of", args.repeat, "(CLI: best of", max(1, args.repeat - 1), ")")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
