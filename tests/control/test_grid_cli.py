"""`tagland grid`: the JSON schema of the issue, the PNG, and one-line errors."""

import json

import pytest

from tagland.cli.main import main


def _json(capsys, *args):
    assert main(["grid", "--json", *args]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("profile", ["linear", "table"])
def test_json_schema_and_values(capsys, profile):
    doc = _json(capsys, "--profile", profile)
    assert doc["size"] == 11 and doc["profile"] == profile and len(doc["cells"]) == 121
    cells = {(c["i"], c["j"]): c for c in doc["cells"]}
    assert set(cells[0, 0]) == {"i", "j", "pitch_deg", "roll_deg"}
    assert (cells[0, 0]["pitch_deg"], cells[0, 0]["roll_deg"]) == (-30.0, -30.0)
    assert (cells[5, 5]["pitch_deg"], cells[5, 5]["roll_deg"]) == (0.0, 0.0)
    assert (cells[10, 10]["pitch_deg"], cells[10, 10]["roll_deg"]) == (30.0, 30.0)
    assert (cells[0, 10]["pitch_deg"], cells[0, 10]["roll_deg"]) == (30.0, -30.0)
    assert cells[3, 5]["roll_deg"] == (-12.0 if profile == "linear" else -10.0)


def test_size_and_max_tilt(capsys):
    doc = _json(capsys, "--size", "5", "--max-tilt", "20")
    cells = {(c["i"], c["j"]): c for c in doc["cells"]}
    assert len(cells) == 25 and cells[4, 0]["roll_deg"] == 20.0 and cells[4, 0]["pitch_deg"] == -20.0
    assert cells[3, 2]["roll_deg"] == 10.0


def test_text_table(capsys):
    assert main(["grid"]) == 0
    out = capsys.readouterr().out
    assert "(-30.0,-30.0)" in out and "(+30.0,+30.0)" in out


def test_png(tmp_path, capsys):
    out = tmp_path / "grid.png"
    assert main(["grid", "--profile", "table", "--png", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert list(tmp_path.iterdir()) == [out]  # no temp file left behind


@pytest.mark.parametrize("args, words", [
    (["--size", "0"], "size"),
    (["--size", "10"], "centre rule"),
    (["--max-tilt", "90"], "max_tilt_deg"),
    (["--profile", "cubic"], "profile"),
    (["--json", "--png", "x.png"], "choose one"),
    (["--png", "/no/such/dir/x.png"], "does not exist"),
])
def test_bad_flags_are_one_line_exit_2(capsys, args, words):
    assert main(["grid", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("tagland: error: ") and words in err[0]


def test_even_size_with_between_rule(capsys):
    doc = _json(capsys, "--size", "4", "--center-rule", "between")
    rolls = sorted({c["roll_deg"] for c in doc["cells"]})
    assert rolls == [-30.0, -10.0, 10.0, 30.0]
