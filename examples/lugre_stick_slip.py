"""Stick-slip with the LuGre friction law: the Canudas de Wit et al. (1995) benchmark.

A 1 kg mass on a spring k = 2 N/m whose far end is pulled at 0.1 m/s, sliding on a
surface with LuGre friction (sigma0 = 1e5 N/m, sigma1 = sqrt(1e5) N s/m, sigma2 = 0.4
N s/m, F_C = 1 N, F_S = 1.5 N, v_s = 1 mm/s; thesis §3.14, Eq. 3.11). The mass sticks
until the spring force reaches about F_S, slips, and sticks again: a periodic
stick-slip cycle.

Run:  .venv/bin/python examples/lugre_stick_slip.py [--t-end 25] [--out lugre.png]
"""

from __future__ import annotations

import argparse

import numpy as np

from judderlab.friction import LuGreFriction
from judderlab.friction.dynamic import CANUDAS_1995, simulate_mass_spring


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=25.0, help="simulated time [s]")
    ap.add_argument("--out", help="write a plot of velocity and forces (PNG) here")
    args = ap.parse_args(argv)

    law = LuGreFriction(**CANUDAS_1995["law"])
    res = simulate_mass_spring(law, mass=CANUDAS_1995["mass"], stiffness=CANUDAS_1995["stiffness"],
                               pull_speed=CANUDAS_1995["pull_speed"], t_end=args.t_end)
    if res.status != "ok":
        print(f"solver failed: {res.message}")
        return 1
    onsets = res.slip_onsets()
    print(f"LuGre stick-slip, {args.t_end:g} s simulated ({res.metadata['solver']})")
    print("slip onsets [s]:", ", ".join(f"{t:.3f}" for t in onsets))
    if onsets.size > 1:
        print(f"period {np.mean(np.diff(onsets)):.3f} s; peak mass speed {res.v.max():.3f} m/s; "
              f"stuck {100 * res.stick_fraction(after=onsets[0]):.0f} % of the time after the first slip; "
              f"peak spring force {res.spring.max():.3f} N (F_S = {law.static:g} N)")
    if args.out:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
        a1.plot(res.t, res.v)
        a1.set_ylabel("mass velocity [m/s]")
        a2.plot(res.t, res.force, label="friction")
        a2.plot(res.t, res.spring, "--", label="spring")
        a2.set_ylabel("force [N]")
        a2.set_xlabel("time [s]")
        a2.legend()
        fig.suptitle("LuGre stick-slip (Canudas de Wit et al. 1995)")
        fig.tight_layout()
        fig.savefig(args.out, dpi=110)
        print(f"plot written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
