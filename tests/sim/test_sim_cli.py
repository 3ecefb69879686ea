"""`tagland sim` bad input: exit 2, one line naming the problem, nothing written, nothing run."""

import os
from pathlib import Path

import pytest





def _nothing_in(d: Path):
    return not d.exists() or not any(d.iterdir())


def test_unknown_scenario_key_in_toml(tmp_path, cli_error):
    f = tmp_path / "s.toml"
    f.write_text("rover_speed = 1.0\nrover_sped = 2.0\n")
    out = tmp_path / "out"
    cli_error(["sim", "--scenario", str(f), "--out", str(out)], "s.toml", "rover_sped")
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


@pytest.mark.parametrize("flag,value,field", [("--rover-speed", "-1", "rover_speed"), ("--rover-speed", "fast", "rover_speed"),
                                              ("--wind", "-3", "wind"), ("--rover-radius", "0", "rover_radius"),
                                              ("--seed", "x", "seed"), ("--max-duration", "nan", "max_duration"),
                                              ("--rover-path", "spiral", "rover_path"), ("--profile", "cubic", "profile")])
def test_bad_flag_values(tmp_path, cli_error, flag, value, field):
    out = tmp_path / "out"
    cli_error(["sim", flag, value, "--out", str(out)], field)
    assert not out.exists()


def test_bad_value_in_toml_names_file_and_field(tmp_path, cli_error):
    f = tmp_path / "s.toml"
    f.write_text('rover_speed = "fast"\n')
    cli_error(["sim", "--scenario", str(f), "--out", str(tmp_path / "o")], "s.toml", "rover_speed")


def test_unknown_controller(tmp_path, cli_error):
    cli_error(["sim", "--controller", "nope", "--out", str(tmp_path / "o")], "controller")
    assert not (tmp_path / "o").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write anywhere")
def test_unwritable_out_dir_as_user(tmp_path, cli_error):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        cli_error(["sim", "--out", str(ro / "run")], "--out")
        assert _nothing_in(ro)
    finally:
        ro.chmod(0o700)


def test_unwritable_out_dir_even_as_root(cli_error):
    """/proc takes no new directories, whoever asks."""
    cli_error(["sim", "--no-video", "--out", "/proc/tagland-sim-test/run"], "--out", "cannot write")
    assert not Path("/proc/tagland-sim-test").exists()


def test_out_under_a_file_is_an_error(tmp_path, cli_error):
    f = tmp_path / "afile"
    f.write_text("x")
    cli_error(["sim", "--no-video", "--out", str(f / "run")], "--out")
    assert f.read_text() == "x" and sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_out_non_empty_dir_is_an_error(tmp_path, cli_error):
    d = tmp_path / "run"
    d.mkdir()
    (d / "keep.txt").write_text("mine")
    cli_error(["sim", "--no-video", "--out", str(d)], "--out", "not an empty directory")
    assert sorted(p.name for p in d.iterdir()) == ["keep.txt"]


def test_out_holding_only_a_batch_lock_is_not_empty_for_sim(tmp_path, cli_error):
    """Only a batch resumes past its own .lock (output_dir.BOOKKEEPING): sim renames its outputs
    into place, which needs an empty directory."""
    d = tmp_path / "run"
    d.mkdir()
    (d / ".lock").write_text("")
    cli_error(["sim", "--no-video", "--out", str(d)], "--out", "not an empty directory")


def test_gcs_without_mavlink(tmp_path, cli_error):
    cli_error(["sim", "--gcs", "udp://127.0.0.1:14550", "--out", str(tmp_path / "o")], "--mavlink")


def test_rover_starting_on_the_vehicle(tmp_path, cli_error):
    out = tmp_path / "o"
    cli_error(["sim", "--no-video", "--rover-radius", "1", "--out", str(out)], "rover starts")
    assert not out.exists() and not list(tmp_path.iterdir())


@pytest.mark.parametrize("speed", [8.0, 10.0])
def test_a_rover_reaching_the_take_off_point_during_the_take_off(tmp_path, cli_error, speed):
    # the default line starts 5 m before the take-off point: at 8-10 m/s the deck is there in
    # 0.3-0.4 s, with the vehicle still on the ground (it used to end 'tipped over', run over)
    f = tmp_path / "fast_line.toml"
    f.write_text(f'rover_path = "line"\nrover_speed = {speed}\n')
    out = tmp_path / "o"
    cli_error(["sim", "--no-video", "--scenario", str(f), "--out", str(out)], "take-off point", "rover_radius")
    assert not out.exists()


def test_a_fast_rover_from_far_enough_away_flies():
    from tagland.config.scenario import ScenarioConfig
    from tagland.sim.world import SimWorld

    SimWorld(ScenarioConfig(rover_path="line", rover_speed=10.0, rover_radius=13.0))  # 1.1 s to 2 m: clear
    SimWorld(ScenarioConfig(preset="highway"))


def test_flags_override_the_scenario_file(tmp_path):
    from tagland.cli.sim import load_scenario

    f = tmp_path / "s.toml"
    f.write_text('rover_speed = 2.0\nrover_path = "line"\ngust = 1.5\n')
    sc = load_scenario(f, {"rover_speed": "0.5", "seed": "7", "wind": None})
    assert (sc.rover_speed, sc.rover_path, sc.gust, sc.seed, sc.wind) == (0.5, "line", 1.5, 7, 0.0)


def test_bad_world_input_presets_faults_waypoints(tmp_path, cli_error):
    out = tmp_path / "out"
    cli_error(["sim", "--scenario", "boat", "--out", str(out)], "boat", "preset")
    f = tmp_path / "f.toml"
    f.write_text('faults = [{kind = "camera_freeze", at_s = 50, duration_s = 5}]\nmax_duration = 40\n')
    cli_error(["sim", "--scenario", str(f), "--out", str(out)], "f.toml", "ends after the flight")
    f.write_text('rover_path = "waypoints"\nrover_waypoints = "nope.csv"\n')
    cli_error(["sim", "--scenario", str(f), "--out", str(out)], "nope.csv", "no such file")
    cli_error(["sim", "--scenario", "faults", "--max-duration", "20", "--out", str(out)], "ends after the flight")
    cli_error(["batch", "--scenario", "boat", "--trials", "1", "--out", str(out)], "boat")
    cli_error(["batch", "--compare", "preset=ship,boat", "--trials", "1", "--out", str(out)], "boat")
    assert not out.exists()
