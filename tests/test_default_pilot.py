"""The pilot `sim`, `batch` and `fly` fly unless told is defined once (tagland.config.pilot.DEFAULT_CONTROLLER)."""

import inspect

from tagland.cli.fly import fly as fly_command
from tagland.cli.sim import sim as sim_command
from tagland.config.fly import FlyConfig
from tagland.config.pilot import DEFAULT_CONTROLLER, PRESETS
from tagland.config.scenario import ScenarioConfig


def test_sim_batch_and_fly_default_to_the_deck_pilot():
    assert DEFAULT_CONTROLLER == "deck" and PRESETS[DEFAULT_CONTROLLER].law == "deck"
    assert ScenarioConfig().controller == DEFAULT_CONTROLLER  # sim and batch: every trial is a ScenarioConfig
    assert FlyConfig(connect="udpin://127.0.0.1:14540", camera="0").controller == DEFAULT_CONTROLLER


def test_the_cli_flags_leave_the_default_to_the_config():
    for command in (sim_command, fly_command):
        assert inspect.signature(command).parameters["controller"].default.default is None, command.__name__


def test_the_result_names_the_profile_only_for_the_matrix_law(tmp_path):
    from tagland.cli.sim import result_paragraph
    from tagland.config.pilot import pilot_config

    def summary(controller):
        return {"outcome": "timeout", "outcome_reason": "time limit", "landed_on_deck": False, "touchdown_offset_m": None,
                "first_detection_s": None, "time_to_land_s": None, "max_tilt_deg": 3.0, "sim_time_s": 10.0,
                "wall_time_s": 1.0, "real_time_factor": 10.0, "seed": 0,
                "scenario": ScenarioConfig(controller=controller).model_dump(),
                "pilot": pilot_config(controller, "linear").model_dump()}

    assert "(linear profile)" in result_paragraph(summary("tagland"), tmp_path)
    for controller in ("deck", "pursuit"):
        assert "profile" not in result_paragraph(summary(controller), tmp_path).split(".")[0], controller
