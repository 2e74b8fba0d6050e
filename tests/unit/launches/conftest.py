"""Shared synthetic launch recordings (signal model, judderlab.launches.synth)."""

import pytest

from judderlab.launches.synth import (
    LaunchSpec,
    SyntheticSettings,
    synthetic_launch_record,
)


def four_launches(**settings):
    """Four launches 40 s apart, judder p2p 2.5 / 1.5 / 0.4 / 1.0 m/s^2 at 9-12 Hz."""
    specs = [LaunchSpec(t_start_s=5.0, p2p_ms2=2.5, frequency_hz=10.0, housing_temp_c=105.0, slip_s=1.6),
             LaunchSpec(t_start_s=45.0, p2p_ms2=1.5, frequency_hz=11.5, housing_temp_c=120.0, slip_s=1.4,
                        phase=1.0),
             LaunchSpec(t_start_s=85.0, p2p_ms2=0.4, frequency_hz=9.0, housing_temp_c=140.0, slip_s=1.8,
                        phase=2.0),
             LaunchSpec(t_start_s=125.0, p2p_ms2=1.0, frequency_hz=12.0, housing_temp_c=130.0, slip_s=1.5,
                        phase=3.0)]
    return synthetic_launch_record(specs, SyntheticSettings(**settings), seed=7)


@pytest.fixture(scope="module")
def four():
    return four_launches()


@pytest.fixture(scope="session")
def make_four():
    """The four-launch recording with other settings: ``make_four(gear_ratio=3.9)``."""
    return four_launches
