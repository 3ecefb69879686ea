"""Whatever a user's scenario, board, calibration or batch file holds, loading it gives a config
that physics can integrate, or one short `UserError` line naming the file; never a hang."""

from __future__ import annotations

import json
import math
import os
import tempfile
import warnings
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tagland.config.scenario import AREA_M, ScenarioConfig
from tagland.errors import UserError
from tests.fuzz import tally

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
                    st.sampled_from([0, -1, 1e308, -1e12, 1e300, 5e-324, 2**63]))
SCALARS = st.one_of(NUMBERS, st.booleans(), st.text(max_size=12), st.sampled_from(["circle", "paper", "table"]))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(st.text("abc", min_size=1, max_size=3), inner, max_size=3)),
                      max_leaves=6)


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + "}"


def toml_doc(d: dict) -> str:
    return "".join(f"{k} = {toml_value(v)}\n" for k, v in d.items())


def promise(area: str, load, text: str | bytes, suffix: str):
    """Load the file; return the result, or None after a UserError that keeps the promise."""
    tally.tried(area)
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"input{suffix}"
        p.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # numpy overflow & co. are a broken promise too
                return load(p)
        except UserError as exc:
            msg = str(exc)
            if str(p) not in msg or "\n" in msg or len(msg) > 400:
                tally.broke(area, f"bad error line: {msg[:200]}")
                raise AssertionError(msg[:400]) from None
            return None
        except Exception as exc:
            tally.broke(area, f"{type(exc).__name__}: {exc}"[:300])
            raise


SCENARIO_KEYS = st.sampled_from(list(ScenarioConfig.model_fields) + ["sped", "tags"])


@SETTINGS
@given(st.dictionaries(SCENARIO_KEYS, VALUES, max_size=6))
def test_scenario_files(doc):
    from tagland.cli.sim import load_scenario

    sc = promise("scenario file", lambda p: load_scenario(p, {}), toml_doc(doc), ".toml")
    if sc is not None:  # every number physics sees is finite and bounded
        for name, value in sc.model_dump().items():
            if isinstance(value, float):
                assert math.isfinite(value) and abs(value) <= max(AREA_M, 3600.0), (name, value)


BOARD = st.fixed_dictionaries({}, optional={
    "family": st.sampled_from(["tag36h11", "tag25h9", 3]), "length_m": NUMBERS, "width_m": NUMBERS,
    "tags": st.lists(st.fixed_dictionaries({"id": st.integers(-2, 600)}, optional={
        "size_m": NUMBERS, "center": st.lists(NUMBERS, max_size=3)}), max_size=3)})


@SETTINGS
@given(BOARD, st.sampled_from([".toml", ".json"]))
def test_board_files(doc, suffix):
    from tagland.vision.board import load_board

    text = toml_doc(doc).replace("tags = [", "tags = [") if suffix == ".toml" else json.dumps(doc)
    if suffix == ".toml" and "tags" in doc:  # arrays of inline tables
        text = toml_doc({k: v for k, v in doc.items() if k != "tags"}) + "tags = " + toml_value(doc["tags"]) + "\n"
    b = promise("board file", load_board, text, suffix)
    if b is not None:
        assert all(math.isfinite(v) for t in b.tags for v in (t.size_m, *t.center_xy))


CALIB_NUMBER = st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.sampled_from([1e308, -1e308, 0.0, 1e6]))


@SETTINGS
@given(st.lists(CALIB_NUMBER, min_size=9, max_size=9), st.lists(CALIB_NUMBER, max_size=6),
       st.integers(-5, 10**6), st.integers(-5, 10**6), st.booleans())
def test_calibration_files(k, dist, width, height, keep_pinhole):
    from tagland.vision.calibration import load_calibration

    if keep_pinhole:
        k[1], k[3], k[6], k[7], k[8] = 0.0, 0.0, 0.0, 0.0, 1.0
    text = (f"image_width: {width}\nimage_height: {height}\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
            f"  data: [{', '.join(repr(x) for x in k)}]\ndistortion_model: plumb_bob\n"
            f"distortion_coefficients:\n  rows: 1\n  cols: {len(dist)}\n  data: [{', '.join(repr(x) for x in dist)}]\n")
    cam = promise("calibration file", load_calibration, text, ".yaml")
    if cam is not None:
        import numpy as np

        with np.errstate(all="raise"):  # projecting with it cannot overflow
            cam.project(np.array([[0.5, -0.3, 4.0]]))


BATCH = st.fixed_dictionaries({}, optional={
    "trials": NUMBERS, "seed": NUMBERS, "workers": NUMBERS, "chunk_size": NUMBERS,
    "scenario": st.dictionaries(SCENARIO_KEYS, SCALARS, max_size=3),
    "vary": st.dictionaries(SCENARIO_KEYS, st.one_of(SCALARS, st.lists(SCALARS, max_size=3),
                                                     st.fixed_dictionaries({"min": NUMBERS, "max": NUMBERS})), max_size=2),
    "compare": st.dictionaries(SCENARIO_KEYS, st.lists(SCALARS, max_size=3), max_size=2)})


@SETTINGS
@given(BATCH)
def test_batch_config_files(doc):
    from tagland.cli.batch import _settings
    from tagland.experiments.plan import build_plan

    def load(p):
        cfg, source = _settings(p, None, {})
        plan = build_plan(cfg, source=source)
        return plan.trials()[:3] if plan.trials_per_arm <= 10_000 else None

    text = "".join(f"{k} = {toml_value(v)}\n" for k, v in doc.items() if not isinstance(v, dict))
    text += "".join(f"[{k}]\n{toml_doc(v)}" for k, v in doc.items() if isinstance(v, dict))
    for trial in promise("batch config file", load, text, ".toml") or []:
        ScenarioConfig.model_validate(trial.scenario)  # every sampled trial is a valid scenario


@pytest.mark.parametrize("make", ["fifo", "device", "directory", "huge", "deep toml", "deep json", "not utf-8"])
@pytest.mark.parametrize("flag", ["sim --scenario", "batch --out OUT --config", "board --out OUT.pdf --board",
                                  "detect --calibration", "detect"])
def test_special_files_are_refused_before_reading(tmp_path, capsys, make, flag):
    """One line, exit 2, nothing written; a FIFO is refused before it is opened for reading (which
    would block until a writer came)."""
    from tagland.cli.main import main

    suffix = ".json" if make == "deep json" else ".yaml" if "calibration" in flag else ".toml"
    p = tmp_path / f"input{suffix}"
    if make == "fifo":
        os.mkfifo(p)
    elif make == "device":
        p = Path("/dev/zero")
    elif make == "directory":
        p.mkdir()
    elif make == "huge":
        p.write_text('family = "' + "x" * (3 << 20) + '"\n')
    elif make == "deep toml":
        p.write_text("a = " + "[" * 3000 + "]" * 3000 + "\n")
    elif make == "deep json":
        p.write_text('{"a":' * 50000 + "1" + "}" * 50000)
    else:
        p.write_bytes(b"\xff\xfe\x00bad = 1\n")
    argv = flag.replace("OUT", str(tmp_path / "out")).split() + [str(p)]
    if flag == "detect --calibration":
        argv.append(str(tmp_path / "none.png"))
    tally.tried("special files")
    rc = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    ok = rc == 2 and len(err) == 1 and err[0].startswith("tagland: error:") and len(err[0]) <= 320
    ok = ok and not (tmp_path / "out").exists() and not (tmp_path / "out.pdf").exists()
    if not ok:
        tally.broke("special files", f"{flag} {make}: rc {rc} {err[-3:]}")
    assert ok, err[-5:]
