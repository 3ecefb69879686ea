"""`tagland board`: a printable board at true scale whose tags decode to the board's ids."""

import numpy as np
import pytest

from tagland.cli.main import main
from tagland.vision.board import default_board
from tagland.vision.board_drawing import _draw_vector, read_png_dpi


def test_png_is_true_scale_and_decodes(tmp_path, capsys):
    from pyapriltags import Detector

    out = tmp_path / "board.png"
    assert main(["board", "--out", str(out), "--dpi", "30"]) == 0
    dpi, img = read_png_dpi(out)
    assert dpi == pytest.approx(30, abs=0.01)
    ppm = 30 / 0.0254
    assert img.shape == (round(3.0 * ppm), round(1.0 * ppm))
    dets = {r.tag_id: r for r in Detector(quad_decimate=1.0).detect(img)}
    assert set(dets) == {0, 1}
    b = default_board()
    for tid, r in dets.items():
        edge = np.mean(np.linalg.norm(r.corners - np.roll(r.corners, -1, axis=0), axis=1)) / ppm
        assert edge == pytest.approx(b.tag(tid).size_m, abs=1.5 / ppm)
        # upright as printed: AprilTag's first corner (BL) is bottom-left
        assert r.corners[0][0] < r.corners[1][0] and r.corners[0][1] > r.corners[3][1]
    assert dets[1].center[1] < dets[0].center[1]  # tag 1 is forward (+x = up on the page)


def test_vector_drawing_decodes(tmp_path):
    import cv2
    from pyapriltags import Detector

    p = tmp_path / "vec.png"
    _draw_vector(default_board(), str(p), fmt="png", dpi=20)  # same figure code as the PDF
    img = cv2.imread(str(p), cv2.IMREAD_GRAYSCALE)
    assert img.shape == (round(3 / 0.0254 * 20), round(1 / 0.0254 * 20))
    assert {r.tag_id for r in Detector(quad_decimate=1.0).detect(img)} == {0, 1}


def test_pdf_written_atomically_and_bad_outputs(tmp_path, capsys):
    out = tmp_path / "b.pdf"
    assert main(["board", "--out", str(out)]) == 0
    assert out.read_bytes()[:5] == b"%PDF-" and [p.name for p in tmp_path.iterdir()] == ["b.pdf"]
    capsys.readouterr()
    for args, problem in [(["--out", str(tmp_path / "b.svg")], ".pdf or .png"),
                          (["--out", str(tmp_path / "nodir" / "b.png")], "does not exist"),
                          (["--out", str(tmp_path / "b.png"), "--dpi", "1100"], "Mpx")]:
        assert main(["board", *args]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and problem in err
    assert [p.name for p in tmp_path.iterdir()] == ["b.pdf"]


def test_pdf_rasterised_is_true_scale_and_decodes(tmp_path):
    """The PDF a user prints: page size, and both tags found at their true size in a raster of it."""
    import pypdfium2 as pdfium
    from pyapriltags import Detector

    out = tmp_path / "board.pdf"
    assert main(["board", "--out", str(out)]) == 0
    b = default_board()
    pdf = pdfium.PdfDocument(str(out))
    try:
        assert len(pdf) == 1
        page = pdf[0]
        pt_per_m = 72 / 0.0254
        assert page.get_size() == pytest.approx((b.width_m * pt_per_m, b.length_m * pt_per_m), abs=0.5)
        dpi = 40
        img = np.array(page.render(scale=dpi / 72, grayscale=True).to_pil().convert("L"))
    finally:
        pdf.close()
    ppm = dpi / 0.0254
    assert img.shape == pytest.approx((b.length_m * ppm, b.width_m * ppm), abs=1)
    dets = {r.tag_id: r for r in Detector(quad_decimate=1.0).detect(img)}
    assert set(dets) == {0, 1}
    for tid, r in dets.items():
        edge = np.mean(np.linalg.norm(r.corners - np.roll(r.corners, -1, axis=0), axis=1)) / ppm
        assert edge == pytest.approx(b.tag(tid).size_m, abs=1.5 / ppm)
        centre_m = (np.array(r.center) - np.array([img.shape[1], img.shape[0]]) / 2) / ppm
        tag = b.tag(tid)
        # page x right = board +y, page y down = board -x (forward is up)
        assert centre_m == pytest.approx([tag.center_xy[1], -tag.center_xy[0]], abs=2 / ppm)
