"""Scenario presets (shipped, selectable by name) and the validation of faults."""

import pytest

from tagland.config import validate
from tagland.config.scenario import ScenarioConfig
from tagland.config.scenario_presets import preset_names, scenario_source
from tagland.errors import UserError


def test_the_five_presets_ship_and_validate_and_the_paper_stays_the_default():
    assert preset_names() == ["city", "faults", "highway", "realistic", "ship"]
    for name in preset_names():
        sc = ScenarioConfig(preset=name)
        assert ScenarioConfig.model_validate(sc.model_dump()) == sc  # a summary's scenario rebuilds the same run
    d = ScenarioConfig()
    assert (d.preset, d.rover_path, d.rover_speed, d.rover_radius, d.latency, d.faults) == (None, "circle", 1.0, 5.0, 0.0, [])
    assert ScenarioConfig(preset="highway").rover_speed == 8.0
    assert ScenarioConfig(preset="highway", rover_speed=6.0).rover_speed == 6.0  # keys beside a preset override it
    r = ScenarioConfig(preset="realistic")
    assert r.latency == 0.15 and r.latency_jitter > 0 and r.wind == 3.0 and r.dropout_burst_s > 0
    assert ScenarioConfig(preset="ship").deck_roll_deg > 0 and ScenarioConfig(preset="city").rover_path == "random"
    assert len({f.kind for f in ScenarioConfig(preset="faults").faults}) == 5


def test_scenario_argument_is_a_file_or_a_preset(tmp_path):
    f = tmp_path / "ship"
    f.write_text("rover_speed = 3.0\n")
    assert scenario_source(f)[0] == {"rover_speed": 3.0}  # an existing file wins over a preset name
    assert scenario_source("ship")[0] == {"preset": "ship"}
    with pytest.raises(UserError, match="nor a scenario preset"):
        scenario_source("boat")
    with pytest.raises(UserError, match="no such file"):
        scenario_source(str(tmp_path / "x.toml"))


@pytest.mark.parametrize("faults, needle", [
    ([{"kind": "meteor", "at_s": 1, "duration_s": 1}], "faults.0.kind"),
    ([{"kind": "link_loss", "at_s": 149.5, "duration_s": 1}], "ends after the flight"),
    ([{"kind": "link_loss", "at_s": -1, "duration_s": 1}], "at_s"),
    ([{"kind": "link_loss", "at_s": 1, "duration_s": 0}], "duration_s"),
    ([{"kind": "link_loss", "at_s": 1, "duration_s": 1, "magnitude_m": 3}], "gps_glitch"),
    ([{"kind": "gps_glitch", "at_s": 1, "duration_s": 1, "magnitude_m": -3}], "magnitude_m"),
    ([{"kind": "gps_glitch", "at_s": 1, "duration_s": 1, "size": 3}], "size"),
])
def test_bad_faults_are_rejected(faults, needle):
    with pytest.raises(UserError, match=needle):
        validate(ScenarioConfig, {"faults": faults}, "s.toml")
