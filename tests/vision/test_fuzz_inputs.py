"""Whatever bytes a user's file holds, loading it either works or raises one-line UserError."""

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tagland.errors import UserError
from tagland.vision.board import load_board
from tagland.vision.calibration import load_calibration

YAMLISH = st.lists(
    st.sampled_from(["%YAML:1.0\n", "---\n", "camera_matrix:\n", "  rows: 3\n", "  cols: 3\n", "  data: [",
                     "1, 0, 2, 0, 1, 2, 0, 0, 1]\n", "]\n", "image_width: 640\n", "image_height: -4\n", "dt: d\n",
                     "distortion_coefficients: !!opencv-matrix\n", "{", "}", ": :", "\"", "nan", "1e999", "\t", "\x00"]),
    max_size=14).map("".join)


def _check(loader, suffix: str, data: bytes) -> None:
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"input{suffix}"
        p.write_bytes(data)
        try:
            loader(p)
        except UserError as exc:
            msg = str(exc)
            assert str(p) in msg and "\n" not in msg


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(YAMLISH.map(str.encode), st.binary(max_size=200)), st.sampled_from([".yaml", ".json", ".yml"]))
def test_calibration_loader_never_raises_anything_else(data, suffix):
    _check(load_calibration, suffix, data)


TOMLISH = st.lists(st.sampled_from(['family = "tag36h11"\n', 'family = "x"\n', "[[tags]]\n", "id = 3\n", "id = -1\n",
                                    "size_m = 0.2\n", "size_m = 1e9\n", "center = [0.1, 0.0]\n", "center = [1]\n",
                                    "length_m = 0\n", "width_m = 2\n", "= =\n", "[tags]\n", "\x00"]), max_size=10)


@settings(max_examples=60, deadline=None)
@given(st.one_of(TOMLISH.map(lambda x: "".join(x).encode()), st.binary(max_size=100)), st.sampled_from([".toml", ".json"]))
def test_board_loader_never_raises_anything_else(data, suffix):
    _check(load_board, suffix, data)


@settings(max_examples=40, deadline=None)
@given(st.binary(max_size=300), st.sampled_from([".png", ".jpg", ".mp4", ".bin"]))
def test_detect_inputs_never_raise_anything_else(data, suffix):
    from tagland.cli.detect import open_source

    def load(p):
        for _ in open_source(str(p)):
            pass

    magic = {".jpg": b"\xff\xd8\xff", ".png": b"\x89PNG\r\n\x1a\n"}.get(suffix, b"")
    _check(load, suffix, magic + data)
