"""Judder onset over friction gradient and driveline damping: the vehicle's Maucher map.

Maucher's Fig. 38 (thesis §4.4) is a matrix of driveline damping against the friction
gradient mu': with high damping a negative mu' matters little, with low damping a small
negative mu' already gives large vibration. :func:`judder_onset_grid` runs the same
matrix as vehicle launches - one batch on the fixed-step kernel, the gradient of a
linear law mu = mu0 + mu' v and the half-shaft damping c3 varied by parameter path - and
rates every launch by Table 2.

Beside the simulated amplitude it gives, per member, the linear damping ratio of the
first slipping mode (:func:`judderlab.vehicle.modes.first_slipping_mode`): judder
grows where it is negative, so the simulated onset and the linear stability boundary
can be compared.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from judderlab.provenance import plain

__all__ = ["ACCEPTABLE_LIMIT_MS2", "JudderGrid", "judder_onset_grid"]


def _acceptable_limit():
    from judderlab.vehicle.rating import TABLE2_MAX, TABLE2_MIN

    # upper edge of note 2.5 (the last acceptable note): midpoint of the gap to note 3
    return (TABLE2_MAX[3] + TABLE2_MIN[4]) / 2.0


ACCEPTABLE_LIMIT_MS2 = _acceptable_limit()
"""Largest peak-to-peak acceleration rated acceptable (note 2.5) by Table 2. [m/s^2]"""


@dataclass
class JudderGrid:
    """Launches over a grid of friction gradient x half-shaft damping.

    Attributes
    ----------
    gradients : ndarray (n_g,)
        friction gradients mu'. [s/m]
    dampings : ndarray (n_c,)
        half-shaft damping c3. [N*m*s/rad]
    p2p_ms2 : ndarray (n_g, n_c)
        judder peak-to-peak acceleration (NaN where the run did not finish or could not
        be measured). [m/s^2]
    frequency_hz, lockup_time_s : ndarray (n_g, n_c)
        judder frequency [Hz] and lock-up time [s] (NaN: none).
    damping_ratio : ndarray (n_g, n_c)
        linear damping ratio of the first slipping mode (< 0: the judder mode grows). [-]
    verdict, status : ndarray of str (n_g, n_c)
        Table 2 verdict (``not rated`` where no amplitude) and the engine's status.
    onset_gradient : ndarray (n_c,)
        per damping, the gradient at which the amplitude crosses the acceptable limit,
        interpolated linearly between grid points (NaN if it does not cross). [s/m]
    mu0, vehicle_name, acceptable_limit_ms2, metadata :
        the law's mu0 [-], the vehicle, the Table 2 limit used [m/s^2], run settings.
    """

    gradients: np.ndarray
    dampings: np.ndarray
    p2p_ms2: np.ndarray
    frequency_hz: np.ndarray
    lockup_time_s: np.ndarray
    damping_ratio: np.ndarray
    verdict: np.ndarray
    status: np.ndarray
    onset_gradient: np.ndarray
    mu0: float
    vehicle_name: str
    acceptable_limit_ms2: float = ACCEPTABLE_LIMIT_MS2
    metadata: dict = field(default_factory=dict)

    def to_records(self) -> list[dict]:
        """One record per launch (JSON-ready)."""
        out = []
        for i, g in enumerate(self.gradients):
            for j, c in enumerate(self.dampings):
                out.append({"gradient_s_m": float(g), "half_shaft_damping_Nms": float(c),
                            "accel_p2p_ms2": plain(self.p2p_ms2[i, j]), "judder_frequency_hz": plain(self.frequency_hz[i, j]),
                            "lockup_time_s": plain(self.lockup_time_s[i, j]),
                            "mode_damping_ratio": plain(self.damping_ratio[i, j]),
                            "verdict": str(self.verdict[i, j]), "status": str(self.status[i, j])})
        return out

    def to_csv_text(self) -> str:
        """The records as CSV with a metadata comment line."""
        rec = self.to_records()
        keys = list(rec[0])
        lines = ["# " + json.dumps({"vehicle": self.vehicle_name, "mu0": self.mu0, **self.metadata}, default=str),
                 ",".join(keys)]
        lines += [",".join("" if r[k] is None else str(r[k]) for k in keys) for r in rec]
        return "\n".join(lines) + "\n"

    def plot(self, ax=None):
        """Amplitude map with the acceptable-limit contour (matplotlib imported here)."""
        from judderlab.vehicle.plots import plot_judder_grid

        return plot_judder_grid(self, ax=ax)


def _onset(gradients, p2p, limit):
    """Per column, the gradient where p2p crosses ``limit`` going from high (negative
    gradients) to low (positive); NaN if it does not cross."""
    order = np.argsort(gradients)
    g = np.asarray(gradients, dtype=float)[order]
    out = np.full(p2p.shape[1], np.nan)
    for j in range(p2p.shape[1]):
        y = p2p[order, j]
        for k in range(g.size - 1, 0, -1):  # from the most positive gradient down
            a, b = y[k - 1], y[k]
            if np.isfinite(a) and np.isfinite(b) and a >= limit > b:
                out[j] = g[k - 1] + (a - limit) / (a - b) * (g[k] - g[k - 1])
                break
    return out


def judder_onset_grid(vehicle, gradients, dampings, *, mu0: float = 0.43, scenario=None, dt: float | None = None,
                      progress=None) -> JudderGrid:
    """Launch ``vehicle`` over every (gradient, half-shaft damping) pair in one batch.

    Parameters
    ----------
    vehicle : VehicleParameters
    gradients : array_like (n_g,)
        friction gradients mu' of mu = mu0 + mu' v. [s/m]
    dampings : array_like (n_c,)
        half-shaft damping c3 (the damping of the driveline's judder mode). [N*m*s/rad]
    mu0 : float
        friction coefficient at zero sliding speed. [-]
    scenario : LaunchScenario, optional
        default ``LaunchScenario()``; the parking brake's release is fixed for the whole
        grid at the time the Coulomb law mu0 gives (so that the batch shares one
        topology and one signal layout).
    dt : float, optional
        kernel step. [s]

    Returns
    -------
    JudderGrid
    """
    from dataclasses import replace

    from judderlab.drivetrain import simulate_batch, with_parameters
    from judderlab.friction.laws import LinearFriction
    from judderlab.vehicle.launch import SPEED_LIMIT, _batch_outputs, launch_result
    from judderlab.vehicle.modes import first_slipping_mode
    from judderlab.vehicle.preset import vehicle_network
    from judderlab.vehicle.scenario import LaunchScenario

    g = np.atleast_1d(np.asarray(gradients, dtype=float))
    c = np.atleast_1d(np.asarray(dampings, dtype=float))
    scenario = LaunchScenario() if scenario is None else scenario
    release = scenario.release_time(vehicle, LinearFriction(mu0))
    scenario = replace(scenario, parking_brake=replace(scenario.parking_brake, release=release))
    G, C = np.meshgrid(g, c, indexing="ij")
    base = vehicle_network(vehicle, LinearFriction(mu0, float(g[0])), scenario)
    params = {"clutch.friction.gradient": G.ravel(), "half_shafts.damping": C.ravel()}
    batch = simulate_batch(base, params, t_end=scenario.t_end, output_interval=scenario.output_interval, dt=dt,
                           outputs=_batch_outputs(base, vehicle), progress=progress, speed_limit=SPEED_LIMIT)
    shape = G.shape
    p2p, freq, lock, zeta = (np.full(shape, np.nan) for _ in range(4))
    verdict = np.full(shape, "not rated", dtype=object)
    status = np.full(shape, "", dtype=object)
    limit = _acceptable_limit()
    for k in range(G.size):
        i, j = np.unravel_index(k, shape)
        law = LinearFriction(mu0, float(G[i, j]))
        veh = vehicle.replace(half_shaft_damping=float(C[i, j]))
        mode = first_slipping_mode(veh, law, scenario)
        net = with_parameters(base, {"clutch.friction.gradient": float(G[i, j]), "half_shafts.damping": float(C[i, j])})
        r = launch_result(batch[k], veh, law, net, mode_hz=mode.frequency_hz)
        zeta[i, j] = mode.damping_ratio
        status[i, j] = r.status
        if r.lockup_time_s is not None:
            lock[i, j] = r.lockup_time_s
        if r.judder is not None and math.isfinite(r.judder.p2p_ms2):
            p2p[i, j] = r.judder.p2p_ms2
            freq[i, j] = r.judder.frequency_hz
        if r.rating is not None:
            verdict[i, j] = r.rating.verdict
    meta = {**batch.metadata, "parking_brake_release_s": release, "scenario_t_end": scenario.t_end}
    return JudderGrid(gradients=g, dampings=c, p2p_ms2=p2p, frequency_hz=freq, lockup_time_s=lock,
                      damping_ratio=zeta, verdict=verdict, status=status, onset_gradient=_onset(g, p2p, limit),
                      mu0=float(mu0), vehicle_name=vehicle.name, acceptable_limit_ms2=limit, metadata=meta)
