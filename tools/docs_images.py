"""Refresh the README's pictures in docs/images/ (a few minutes of CPU):

    python tools/docs_images.py [--trials N] [-j JOBS]

- `onboard.png`: a frame of the default `tagland sim`'s onboard video (Figure 4 overlay: the
  11x11 matrix, the selected cell, the tag boxes and ids, the HUD), mid-descent;
- `fig9_plan.png`: Fig. 9 of that landing (vehicle and rover trajectories in plan view);
- `batch_report.png`: two plots of the report of
  `tagland batch --trials N --compare controller=tagland,pursuit --compare rover_speed=1,2,3`
  (success rate vs rover speed, touchdown points on the board), side by side.
"""

from __future__ import annotations

import argparse
import base64
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parents[1] / "docs" / "images"
ONBOARD_BEFORE_TOUCHDOWN_S = 3.0  # low in the tracked descent (~3 m up at the deck pilot's 1 m/s), both tags seen


def flight(tmp: Path) -> None:
    import av
    import cv2

    from tagland.config.scenario import ScenarioConfig
    from tagland.sim.runner import simulate

    run = tmp / "sim"
    summary = simulate(ScenarioConfig(), run, video=True)
    shutil.copy(run / "fig9_plan.png", DOCS / "fig9_plan.png")
    want = summary["touchdown_time_s"] - ONBOARD_BEFORE_TOUCHDOWN_S
    with av.open(str(run / "onboard.mp4")) as f:
        stream = f.streams.video[0]
        for k, frame in enumerate(f.decode(stream)):
            if k / float(stream.average_rate) >= want:
                cv2.imwrite(str(DOCS / "onboard.png"), frame.to_ndarray(format="bgr24"))
                break
    print(f"onboard.png at t = {want:.1f} s, fig9_plan.png: {summary['outcome']}, "
          f"offset {summary['touchdown_offset_m']:.2f} m")


def batch(tmp: Path, trials: int, jobs: int) -> None:
    import cv2

    out = tmp / "batch"
    cmd = [sys.executable, "-m", "tagland.cli.main", "batch", "--out", str(out), "--trials", str(trials),
           "-j", str(jobs), "--compare", "controller=tagland,pursuit", "--compare", "rover_speed=1,2,3"]
    subprocess.run(cmd, check=True)
    html = (out / "report.html").read_text()
    imgs = dict(re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,([^"]+)"', html))
    panels = []
    for title in ("Success rate vs rover speed", "Touchdown points on the board"):
        img = cv2.imdecode(np.frombuffer(base64.b64decode(imgs[title]), np.uint8), cv2.IMREAD_COLOR)
        panels.append(img)
    h = max(p.shape[0] for p in panels)
    panels = [cv2.copyMakeBorder(p, 0, h - p.shape[0], 0, 0, cv2.BORDER_CONSTANT, value=(255, 255, 255)) for p in panels]
    cv2.imwrite(str(DOCS / "batch_report.png"), np.hstack(panels))
    print(f"batch_report.png from {trials} trials per arm ({' '.join(cmd[3:])})")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=4, help="trials per arm of the batch (6 arms)")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    DOCS.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="tagland-docs-") as d:
        flight(Path(d))
        batch(Path(d), a.trials, a.jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
