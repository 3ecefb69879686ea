"""Pilot configuration: presets, validation that names the field."""

import math

import pytest

from tagland.config import validate
from tagland.config.pilot import PRESETS, PilotConfig, pilot_config
from tagland.errors import UserError


def test_paper_preset_is_the_printed_law():
    c = PRESETS["paper"]
    assert (c.grid.size, c.grid.profile, c.grid.max_tilt_deg, c.grid.aim, c.grid.yaw) == (11, "linear", 30.0, "tag", "zero")
    assert c.grid.damping_deg_per_m_s == 0.0 and c.grid.update_period_s == 0.1
    d = c.descent
    assert (d.law, d.fast_above_px, d.final_above_px, d.slow_rate_m_s, d.fast_rate_m_s, d.final_action) == (
        "pixel", 77.0, 100.0, 0.125, 0.833, "land")
    assert c.mission.takeoff_altitude_m == 8.0


def test_tagland_thresholds_coincide_with_77_and_100_px_for_the_reference_tag():
    d = PRESETS["tagland"].descent
    f = 320 / math.tan(1.0)
    assert d.law == "range" and d.final_action == "track"
    assert d.fast_height_m == pytest.approx(f * 0.5 / 77) and d.fast_height_m == pytest.approx(1.334, abs=1e-3)
    assert d.final_height_m == pytest.approx(f * 0.5 / 100) and d.final_height_m == pytest.approx(1.027, abs=1e-3)
    assert PRESETS["tagland"].grid.aim == "board"


def test_pilot_config_helper():
    assert pilot_config("tagland", "table").grid.profile == "table"
    assert pilot_config("paper", "linear").name == "paper"
    assert pilot_config("paper", None, {"descent": {"slow_rate_m_s": 0.3}}).descent.slow_rate_m_s == 0.3
    with pytest.raises(UserError, match="controller: unknown pilot preset 'nope'"):
        pilot_config("nope", "linear")
    with pytest.raises(UserError, match="profile"):
        pilot_config("paper", "cubic")
    with pytest.raises(UserError, match="descent.fast_rate_m_s"):
        pilot_config("paper", None, {"descent": {"fast_rate_m_s": -1}})


@pytest.mark.parametrize("data, field", [
    ({"grid": {"size": 0}}, "grid.size"),
    ({"grid": {"size": 10}}, "grid.size"),
    ({"descent": {"slow_rate_m_s": -0.1}}, "descent.slow_rate_m_s"),
    ({"descent": {"fast_rate_m_s": -2}}, "descent.fast_rate_m_s"),
    ({"grid": {"max_tilt_deg": 90}}, "grid.max_tilt_deg"),
    ({"grid": {"max_tilt_deg": 120}}, "grid.max_tilt_deg"),
    ({"grid": {"max_tilt_deg": float("nan")}}, "grid.max_tilt_deg"),
    ({"thrust": {"min_thrust": 0.95}}, "thrust"),
    ({"grid": {"sise": 11}}, "grid.sise"),
])
def test_bad_configuration_is_rejected_naming_the_field(data, field):
    with pytest.raises(UserError) as e:
        validate(PilotConfig, data, "pilot.toml")
    msg = str(e.value)
    assert msg.startswith("pilot.toml: ") and field in msg and "\n" not in msg


def test_even_size_with_a_centre_rule_is_accepted():
    assert validate(PilotConfig, {"grid": {"size": 10, "center_rule": "between"}}, "x").grid.size == 10
    with pytest.raises(UserError, match="centre rule"):
        validate(PilotConfig, {"grid": {"size": 10}}, "x")
