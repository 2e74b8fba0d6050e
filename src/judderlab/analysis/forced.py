"""Forced judder: a pulsating normal force at the slip frequency (Maucher's Fig. 41).

The second cause of judder (thesis ch. 4, §4.4 and Fig. 41): a normal force that fluctuates once per
revolution of slip (non-parallel disc, crankshaft axial vibration, misalignment),

    F_n(t) = F_0 (1 + p sin(Omega t)),  Omega = w_slip                              (1)

With a Coulomb facing (mu' = 0) the clutch torque i F_n r_m mu then carries the
harmonic i p F_0 r_m mu(v_op) at Omega, which drives the network like any torque between
the clutch's nodes. Its linear steady-state response is

    Q(Omega) = (K - Omega^2 M + i Omega C)^-1 g T_a,  T_a = i p F_0 r_m mu(v_op)      (2)

(M, C, K, g from :func:`judderlab.analysis.linear.linearize`); the driveline resonates
when the slip speed matches a natural frequency, with a peak set by the damping.

:func:`bench_pulsation_sweep` runs Eq. (1) on the judder bench (motor at the slip speed,
disc on its bar, the thesis's default 1500 N +-5 %, mu = 0.5 constant) over slip speeds
and damping values by batched simulation, and gives Eq. (2) beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from judderlab.errors import ModelError
from judderlab.units import RAD_S_TO_RPM

__all__ = ["PulsationSweep", "bench_pulsation_sweep", "forced_response", "harmonic_amplitude"]


def forced_response(model, clutch: str, frequencies_hz, torque_amplitude: float) -> dict:
    """Eq. (2): steady-state complex amplitude of every node for a harmonic clutch torque.

    Parameters
    ----------
    model : LinearModel
        the linearised network (the clutch "slipping").
    clutch : str
        the clutch whose torque pulsates.
    frequencies_hz : array_like
        forcing frequencies Omega / (2 pi). [Hz]
    torque_amplitude : float
        T_a, amplitude of the torque on the clutch's node b. [N m]

    Returns
    -------
    dict of node -> ndarray (complex)
        angle amplitude per frequency [rad]; prescribed nodes 0.
    """
    if clutch not in model.clutch_vectors:
        raise ModelError(f"'{clutch}' is not a slipping clutch of the linear model", field="clutch")
    g = model.clutch_vectors[clutch]
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    q = np.empty((f.size, model.n_dof), dtype=complex)
    for k, fk in enumerate(f):
        w = 2 * math.pi * fk
        q[k] = np.linalg.solve(model.K - w * w * model.M + 1j * w * model.C, g * torque_amplitude)
    out = {}
    for node, (j, r) in model.node_map.items():
        if node != "ground":
            out[node] = r * q[:, j] if j >= 0 else np.zeros(f.size, dtype=complex)
    return out


def harmonic_amplitude(t, x, frequency_hz):
    """Amplitude of the component of ``x`` at ``frequency_hz`` (least squares with an offset).

    t [s], x (n,) -> amplitude [unit of x].
    """
    w = 2 * math.pi * frequency_hz
    A = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(math.hypot(coef[1], coef[2]))


@dataclass(frozen=True)
class PulsationSweep:
    """Result of :func:`bench_pulsation_sweep`; arrays shaped (len(damping), len(slip_speed)).

    slip_speed [rad/s]; frequency_hz forcing frequency = slip speed / 2 pi [Hz]; damping
    [N m s/rad]; amplitude_sim and amplitude_linear: bar-angle amplitude at the forcing
    frequency [rad]; status per point; metadata: version and inputs.
    """

    slip_speed: np.ndarray
    frequency_hz: np.ndarray
    damping: np.ndarray
    amplitude_sim: np.ndarray
    amplitude_linear: np.ndarray
    status: np.ndarray
    metadata: dict

    def plot(self, ax=None):
        """Amplitude over slip speed per damping: simulation (dots) and Eq. (2) (lines)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.5))
        rpm = self.slip_speed * RAD_S_TO_RPM
        for i, c in enumerate(self.damping):
            line, = ax.plot(rpm, self.amplitude_linear[i], label=f"C = {c:g} N m s/rad, linear")
            ax.plot(rpm, self.amplitude_sim[i], "o", color=line.get_color(), ms=4)
        ax.set_xlabel("slip speed [rpm]")
        ax.set_ylabel("bar angle amplitude [rad]")
        ax.set_title("forced judder: normal force +-5 % at the slip frequency (dots: simulation)")
        ax.legend(fontsize=8)
        return ax


def bench_pulsation_sweep(slip_speeds, damping, *, normal_force=1500.0, pulsation=0.05, mu0=0.5,
                          parameters=None, t_end=6.0, settle=4.0, dt=None) -> PulsationSweep:
    """Eq. (1) on the judder bench over slip speeds x damping values, with Eq. (2) beside it.

    Parameters
    ----------
    slip_speeds : array_like
        motor speeds = slip speeds (the disc oscillates about rest). [rad/s]
    damping : array_like
        machine damping values C_maq. [N m s/rad]
    normal_force : float
        mean clamp load F_0 (default 1500 N, Fig. 41). [N]
    pulsation : float
        relative amplitude p (default 0.05). [-]
    mu0 : float
        Coulomb friction coefficient (mu' = 0). [-]
    parameters : BenchParameters, optional
        inertia, stiffness, radius, surfaces (thesis defaults).
    t_end, settle : float
        simulated time and start of the analysed steady state [s]; the free transient
        decays like exp(-C t / 2J), so ``settle`` must be several 2J/C.

    Notes
    -----
    The disc starts at its mean equilibrium angle i F_0 r_m mu0 / K so that only the
    forced response (and a small transient) remains. Points where the clutch sticks
    (the disc's speed amplitude reaching the slip speed) get status "stick-slip": the
    linear response no longer applies there.
    """
    from judderlab import __version__
    from judderlab.analysis.linear import linearize
    from judderlab.bench.preset import BenchParameters
    from judderlab.drivetrain import (
        Clutch,
        Constant,
        Damper,
        Inertia,
        Network,
        Product,
        Sine,
        SpeedSource,
        SpringDamper,
        Sum,
        simulate_batch,
    )
    from judderlab.drivetrain.network import with_parameters
    from judderlab.friction.laws import LinearFriction

    p = BenchParameters() if parameters is None else parameters
    w = np.atleast_1d(np.asarray(slip_speeds, dtype=float))
    c = np.atleast_1d(np.asarray(damping, dtype=float))
    if np.any(w <= 0) or np.any(~np.isfinite(w)):
        raise ModelError("expected slip speeds > 0 rad/s", field="slip_speeds")
    if np.any(c < 0) or np.any(~np.isfinite(c)):
        raise ModelError("expected damping values >= 0 N m s/rad", field="damping")
    if not 0 < pulsation < 1:
        raise ModelError(f"expected a pulsation between 0 and 1, got {pulsation!r}", field="pulsation")
    if not 0 < settle < t_end:
        raise ModelError(f"expected 0 < settle < t_end, got {settle!r}, {t_end!r}", field="settle")
    theta_eq = p.surfaces * normal_force * p.mean_radius * mu0 / p.stiffness
    force = Product((Constant(float(normal_force)), Sum((Constant(1.0), Sine(float(pulsation), 1.0)))))
    net = Network((
        SpeedSource("motor", "motor", Constant(float(w[0]))),
        Inertia("disc", p.inertia, phi0=theta_eq),
        SpringDamper("bar", "disc", "ground", stiffness=p.stiffness),
        Damper("brake", "disc", float(c[0])),
        Clutch("clutch", "motor", "disc", force, LinearFriction(mu0, 0.0), p.mean_radius, p.surfaces),
    ))
    W, Cm = np.meshgrid(w, c)
    members = {"motor.speed.value": W.ravel(), "clutch.normal_force.terms.1.terms.1.frequency": W.ravel() / (2 * math.pi),
               "brake.damping": Cm.ravel()}
    res = simulate_batch(net, members, t_end=t_end, output_interval=2e-3, dt=dt,
                         outputs=["disc.phi", "clutch.mode"], energy=False)
    phi = res.column("disc.phi")
    mode = res.column("clutch.mode")
    m = res.t >= settle
    amp_sim = np.empty(W.size)
    status = []
    for b in range(W.size):
        if res.status[b] != "ok":
            amp_sim[b] = np.inf
            status.append(res.status[b])
            continue
        amp_sim[b] = harmonic_amplitude(res.t[m], phi[b, m], W.ravel()[b] / (2 * math.pi))
        status.append("stick-slip" if np.any(mode[b, m] == 0) else "ok")
    T_a = p.surfaces * pulsation * normal_force * p.mean_radius * mu0
    amp_lin = np.empty_like(Cm)
    for i, ci in enumerate(c):
        model = linearize(with_parameters(net, {"brake.damping": float(ci)}), clutch_states={"clutch": "slipping"},
                          time=0.0)
        amp_lin[i] = np.abs(forced_response(model, "clutch", w / (2 * math.pi), T_a)["disc"])
    meta = {"judderlab": __version__, "normal_force_N": normal_force, "pulsation": pulsation, "mu0": mu0,
            "bench": {k: getattr(p, k) for k in p.__dataclass_fields__}, "t_end_s": t_end, "settle_s": settle,
            "solver": res.metadata.get("method"), "dt_s": res.metadata.get("dt")}
    return PulsationSweep(slip_speed=w, frequency_hz=w / (2 * math.pi), damping=c,
                          amplitude_sim=amp_sim.reshape(W.shape), amplitude_linear=amp_lin,
                          status=np.asarray(status, dtype=object).reshape(W.shape), metadata=meta)
