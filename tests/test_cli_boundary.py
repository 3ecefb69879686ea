"""The CLI's error boundary: bad input is one line on stderr and exit status 2."""

import subprocess
import sys

import pytest

from tagland.cli.main import main
from tagland.config import StrictModel, load_toml, validate
from tagland.errors import UserError


def test_unknown_command_is_one_line_exit_2(capsys):
    assert main(["no-such-command"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no-such-command" in err[0]


def test_unknown_option_is_one_line_exit_2(capsys):
    assert main(["info", "--no-such-flag"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--no-such-flag" in err[0]


def test_version_runs_as_console_script():
    out = subprocess.run([sys.executable, "-m", "tagland.cli.main", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("tagland ")


class _Example(StrictModel):
    speed_m_s: float = 1.0


def test_validate_names_the_unknown_key():
    with pytest.raises(UserError, match="scenario.toml: unknown key 'sped'"):
        validate(_Example, {"sped": 2}, "scenario.toml")


def test_validate_names_the_bad_field():
    with pytest.raises(UserError, match="speed_m_s"):
        validate(_Example, {"speed_m_s": "fast"}, "flags")


def test_load_toml_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    with pytest.raises(UserError, match="bad.toml: not valid TOML"):
        load_toml(bad)
    with pytest.raises(UserError, match="missing.toml: no such file"):
        load_toml(tmp_path / "missing.toml")
    with pytest.raises(UserError, match="is a directory"):
        load_toml(tmp_path)
