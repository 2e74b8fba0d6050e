"""One rating window: a simulated launch and the same launch recorded and rated get one note.

``judderlab launch`` rates the model's clean acceleration; ``vehicle-synth`` records the same
launch (accelerometer with gravity on the 16 % grade, offset, 0.03 m/s^2 noise; speed
pick-ups with noise; 1 kHz) and ``judderlab rate`` finds and rates it from the recording
alone. Both go through judderlab.vehicle.judder_metrics.rating_window (motion start to
lock-up - 0.1 s). Before that window was shared, the simulation started at the road's
breakaway and the recording at take-up: C180 + mu = 0.43 + 0.005 v rated note 1.5 simulated
and 2.5 recorded.

Laws: the thesis's C180 launches (Figs. 74-75), mu = 0.43 - 0.0015 v (judder) and
0.43 + 0.013 v (none), and 0.43 + 0.005 v (F6 at 150 degC, the case that disagreed).

Tolerance on the amplitude: rel 2 % + abs 0.02 m/s^2. Measured (c180 preset before the
tyre-road contact): +0.07 ... -0.24 % with judder (5.18 m/s^2), -4 ... +1.5 % on the 0.22
m/s^2 launch without. Where the difference comes from: the window's end (the detector's
lock-up is 25-85 ms after the model's last stick, so the recording's window ends that much
later; a growing judder's largest cycle can be there: 2 %), and the in-band noise (0.03
m/s^2 white noise in the half-octave band around 10.8 Hz: sigma 0.0037 m/s^2; the
largest cycle's max - min picks up to ~5 sigma, 0.02 m/s^2). The note must be equal unless
the amplitude lies within that tolerance of a Table 2 edge (then a neighbour is also
accepted; with the c180 preset of this writing none of the three is that close).
"""

import pytest

from judderlab.friction.materials import load_material, parse_law
from judderlab.launches.analysis import AnalysisSettings
from judderlab.launches.campaign import rate_record
from judderlab.launches.synth import rating_edges
from judderlab.launches.vehicle_synth import vehicle_campaign
from judderlab.vehicle.launch import simulate_launch
from judderlab.vehicle.preset import c180

REL, ABS = 0.02, 0.02


def _material(tmp_path, slope):
    path = tmp_path / "one_law.toml"
    path.write_text(f'name = "one-law"\nsource = "test"\n[conditions.60C]\nlaw = "linear"\nmu0 = 0.43\n'
                    f'gradient = "{slope} s/m"\ntemperature = "60 degC"\n')
    return load_material(path)


@pytest.mark.parametrize("slope", ["-0.0015", "0.013", "0.005"])
def test_simulated_and_recorded_launch_get_the_same_note(tmp_path, slope):
    law = parse_law(f"linear(mu0=0.43, slope={slope})")
    sim = simulate_launch(c180(), law)  # as judderlab launch --preset c180 --law ...
    assert sim.ok and sim.rating is not None, sim.message
    # two launches at one temperature (one law): the gear ratio is estimated from their locked phases
    record, truth = vehicle_campaign(_material(tmp_path, slope), n_launches=2, after_cooling=0,
                                     first_temp_c=60.0, last_temp_c=60.0, seed=1)
    assert truth[0]["p2p_ms2"] == pytest.approx(sim.accel_p2p_ms2, rel=1e-9)  # the same launch
    assert truth[0]["rating_note"] == sim.rating.note
    near_edge = any(abs(sim.accel_p2p_ms2 - e) <= REL * e + ABS for e in rating_edges())
    for settings in (AnalysisSettings(mode_hz=sim.mode_hz), AnalysisSettings()):  # --mode, or the spectral peak
        rated = rate_record(record, settings=settings)
        assert len(rated.launches) == 2
        for x in rated.launches:
            assert x.rated, x.problem
            assert x.accel_p2p_ms2 == pytest.approx(sim.accel_p2p_ms2, rel=REL, abs=ABS)
            # the same note; next to a Table 2 edge (within the tolerance) also a neighbour
            allowed = {sim.rating.note} | ({sim.rating.note - 0.5, sim.rating.note + 0.5} if near_edge else set())
            assert x.rating_note in allowed, (x.accel_p2p_ms2, sim.accel_p2p_ms2)
            # both state the window and the rule; the recording's window starts within a
            # sample or two of the model's (the same threshold on a noisy trace)
            assert x.window_rule == sim.judder.window_rule
            start = truth[x.number - 1]["rating_window_s"][0]
            assert x.rating_window_s[0] == pytest.approx(start, abs=0.003)
