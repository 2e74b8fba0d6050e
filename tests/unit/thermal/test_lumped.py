"""Lumped thermal model of pressure plate and flywheel (judderlab.thermal)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from judderlab.errors import ModelError
from judderlab.thermal import (
    ClutchThermal,
    cooling_time,
    heat_capacity,
    newton_cooling,
    shipped_thermal,
    steady_cycle_temperature,
    temperature_rise,
    thermal_from_mapping,
)


def test_shipped_parameters_are_the_documented_ones():
    t = shipped_thermal()
    assert t.flywheel_mass == 8.16  # thesis ch. 7
    assert t.plate_capacity == pytest.approx(3.7 * 480.0, rel=1e-15)
    assert t.ambient == 25.0
    assert 0.0 <= t.plate_share <= 1.0


def test_rise_per_engagement_is_energy_over_heat_capacity():
    t = ClutchThermal(plate_mass=4.0, flywheel_mass=8.0, specific_heat=500.0, plate_share=0.6)
    s = t.heat(t.initial(30.0), 10_000.0)
    # 0.6 * 10 kJ / (4 kg * 500 J/(kg K)) = 3 K; 0.4 * 10 kJ / (8 * 500) = 1 K (exact up to rounding)
    assert s.plate - 30.0 == pytest.approx(3.0, rel=1e-12)
    assert s.flywheel - 30.0 == pytest.approx(1.0, rel=1e-12)
    assert temperature_rise(5000.0, heat_capacity(2.0, 500.0)) == pytest.approx(5.0, rel=1e-15)
    # energy balance: heat content gained equals the energy dissipated
    gained = (s.plate - 30.0) * t.plate_capacity + (s.flywheel - 30.0) * t.flywheel_capacity
    assert gained == pytest.approx(10_000.0, rel=1e-12)


def test_cooling_follows_the_time_constant():
    t = ClutchThermal(plate_time_constant=600.0, flywheel_time_constant=300.0, ambient=20.0)
    s = t.cool(t.initial(220.0), 600.0)
    # after one time constant the excess over ambient is 1/e of the start (closed form)
    assert (s.plate - 20.0) / 200.0 == pytest.approx(math.exp(-1.0), rel=1e-12)
    assert (s.flywheel - 20.0) / 200.0 == pytest.approx(math.exp(-2.0), rel=1e-12)
    assert s.time == 600.0
    # independent check: integrate C dT/dt = -(C / tau)(T - Ta) numerically (rtol 1e-10)
    sol = solve_ivp(lambda _, y: -(y - 20.0) / 600.0, (0.0, 1500.0), [220.0], rtol=1e-11, atol=1e-11)
    assert newton_cooling(220.0, 20.0, 1500.0, 600.0) == pytest.approx(sol.y[0, -1], rel=1e-9)
    # the time to cool back inverts the closed form
    w = cooling_time(220.0, 80.0, 20.0, 600.0)
    assert newton_cooling(220.0, 20.0, w, 600.0) == pytest.approx(80.0, rel=1e-12)
    assert cooling_time(50.0, 80.0, 20.0, 600.0) == 0.0
    assert cooling_time(50.0, 20.0, 20.0, 600.0) == math.inf


def test_periodic_steady_state():
    t = ClutchThermal()
    rise, period = 4.0, 30.0
    s = t.initial()
    q = math.exp(-period / t.plate_time_constant)
    for _ in range(5000):  # many cycles: the transient decays as q^n, q^5000 ~ 1e-73
        s = t.cool(s.__class__(s.plate + rise, s.flywheel, s.time), period)
    peak = s.plate / q - (t.ambient / q - t.ambient)  # undo the last cooling: the peak after a rise
    assert peak == pytest.approx(steady_cycle_temperature(rise, t.ambient, period, t.plate_time_constant), rel=1e-9)


def test_bad_parameters():
    with pytest.raises(ModelError, match="plate_share"):
        ClutchThermal(plate_share=1.5)
    with pytest.raises(ModelError, match="thermal.plate_mass"):
        ClutchThermal(plate_mass=0.0)
    with pytest.raises(ModelError, match="unknown key"):
        thermal_from_mapping({"mass": 3.0})
    t = thermal_from_mapping({"plate_time_constant": "15 min", "ambient": "30 degC"})
    assert t.plate_time_constant == 900.0 and t.ambient == pytest.approx(30.0)
    assert np.isfinite(t.plate_capacity)
