"""The waypoint file through the one file boundary, and `--set rover_path=waypoints` in `tagland batch`."""

import os
from pathlib import Path

import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.config.waypoints import MAX_BYTES, load_waypoints

GOOD = "t,north,east\n0,10,0\n5,10,10\n10,0,10\n"




@pytest.mark.parametrize("name, body, needle", [
    ("missing.csv", None, "no such file"),
    ("one.csv", "t,north,east\n0,1,1\n", "at least two"),
    ("unsorted.csv", "t,north,east\n0,1,1\n2,2,2\n1,3,3\n", "not sorted"),
])
def test_a_bad_waypoint_file_in_a_batch_is_one_line_exit_2_and_nothing_runs(tmp_path, cli_error, name, body, needle):
    f = tmp_path / name
    if body is not None:
        f.write_text(body)
    out = tmp_path / "out"
    cli_error(["batch", "--out", str(out), "--trials", "1", "-j", "1", "--no-progress",
                              "--set", "rover_path=waypoints", "--set", f"rover_waypoints={f}"], name, needle)
    assert not out.exists()


def test_waypoints_without_a_file_is_one_line_exit_2(tmp_path, cli_error):
    cli_error(["batch", "--out", str(tmp_path / "o"), "--trials", "1", "--no-progress",
                              "--set", "rover_path=waypoints"], "rover_waypoints")


def test_the_file_boundary_refuses_a_fifo_and_a_huge_file(tmp_path):
    fifo = tmp_path / "track.csv"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="FIFO"):
        load_waypoints(fifo)  # refused at once, never blocks waiting for a writer
    big = tmp_path / "big.csv"
    big.write_text(GOOD + "1,1,1\n" * (MAX_BYTES // 6 + 1))
    with pytest.raises(ValueError, match="larger than"):
        load_waypoints(big)


def test_the_path_is_resolved_once_where_the_scenario_is_validated(tmp_path, monkeypatch):
    (tmp_path / "track.csv").write_text(GOOD)
    monkeypatch.chdir(tmp_path)
    sc = ScenarioConfig(rover_path="waypoints", rover_waypoints="track.csv")
    assert Path(sc.rover_waypoints) == (tmp_path / "track.csv").resolve()
    monkeypatch.chdir("/")  # a worker elsewhere reads the same file
    assert ScenarioConfig(**sc.model_dump()).rover_waypoints == sc.rover_waypoints
