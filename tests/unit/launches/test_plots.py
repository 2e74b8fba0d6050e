"""Campaign plots draw what they say (matplotlib Agg) and the frame view of the rows."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from judderlab.launches.campaign import JSON_KEYS, rate_record
from judderlab.launches.synth import drop_channel


@pytest.fixture(scope="module")
def rated(four):
    record, truth = four
    return rate_record(drop_channel(record, "longitudinal_acceleration", truth[3]["t_start_s"] + 0.5,
                                    truth[3]["t_start_s"] + 0.6), file="four.tdms")


def test_amplitude_temperature_plot_has_every_rated_launch(rated):
    ax = rated.plot_amplitude_temperature()
    points = np.concatenate([c.get_offsets() for c in ax.collections if len(c.get_offsets())])
    drawn = sorted(map(tuple, np.round(points, 6)))
    expected = sorted((round(x.face_temp_c, 6), round(x.accel_p2p_ms2, 6)) for x in rated.launches if x.rated)
    assert drawn == expected and len(expected) == 3  # launch 4 is not rated (accelerometer drop-out)
    plt.close(ax.figure)


def test_worst_launch_trace_marks_slip_and_band(rated):
    ax_a, ax_w = rated.plot_launch()
    worst = rated.worst()
    assert worst.number == 1 and f"launch {worst.number}" in ax_a.get_title()
    labels = [line.get_label() for line in ax_a.get_lines()]
    assert labels[0] == "raw acceleration" and labels[1].startswith("band-passed")
    band = ax_a.get_lines()[1]
    # the band-passed curve spans the slip window, offset by the static part
    assert band.get_xdata()[0] == pytest.approx(worst.t_start_s, abs=2e-3)
    assert np.ptp(band.get_ydata()) == pytest.approx(worst.accel_p2p_ms2, rel=0.05)
    assert len(ax_w.get_lines()) == 2
    plt.close(ax_a.figure)


def test_unrated_launch_trace_says_why(rated):
    ax_a, _ = rated.plot_launch(4)
    assert "not rated" in ax_a.get_title()
    plt.close(ax_a.figure)


def test_to_frame(rated):
    pytest.importorskip("pandas")
    frame = rated.to_frame()
    assert list(frame.columns) == list(JSON_KEYS) and len(frame) == 4
    assert frame["rated"].tolist() == [True, True, True, False]
