import json

from tagland.cli.main import main


def test_bench_vision_reports_numbers_and_agreement(capsys):
    assert main(["bench", "vision", "--frames", "12", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["ms"]) == {"render", "full_decimate1", "full_decimate2", "tracking"}
    assert all(v["median"] > 0 and v["p95"] >= v["median"] for v in out["ms"].values())
    assert out["tracking_agrees_with_full_frame"] == 1.0 and out["frames_with_tags"]["tracking"] == 12
    assert out["height_error_pct"]["frames"] == 12 and out["height_error_pct"]["max"] < 2.0
