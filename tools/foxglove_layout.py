"""Write docs/foxglove_layout.json: a Foxglove layout for flight.mcap (or a `--foxglove` live flight).

    python tools/foxglove_layout.py [OUT.json]

3D scene following the vehicle (board, rover, vehicle and camera frames; display frame `map`,
ENU), the onboard image with its annotations and calibration, the pilot's height estimate and
Pw, the attitude setpoint, and the pilot's status as raw messages. Built with the Foxglove SDK's
layout types (`foxglove.layouts`), so the file is in the format Foxglove imports.
"""

from __future__ import annotations

import sys
from pathlib import Path

import foxglove.layouts as fl


def layout() -> fl.Layout:
    three_d = fl.ThreeDeePanel(title="flight", config=fl.ThreeDeeConfig(follow_tf="vehicle", fixed_frame="map",
                                                                         follow_mode="follow-position"))
    image = fl.ImagePanel(title="onboard camera", config=fl.ImageConfig(image_mode=fl.ImageModeConfig(
        image_topic="/camera/image", calibration_topic="/camera/calibration",
        annotations={"/camera/annotations": fl.ImageAnnotationSettings(visible=True)})))
    height = fl.PlotPanel(title="height and Pw", config=fl.PlotConfig(paths=[
        fl.PlotSeries(value="/pilot/status.height_estimate_m"), fl.PlotSeries(value="/pilot/status.pixel_width")]))
    attitude = fl.PlotPanel(title="attitude setpoint (deg)", config=fl.PlotConfig(paths=[
        fl.PlotSeries(value="/autopilot.sp_pitch_deg"), fl.PlotSeries(value="/autopilot.sp_roll_deg")]))
    status = fl.RawMessagesPanel(title="pilot", config=fl.RawMessagesConfig(topic_path="/pilot/status"))
    right = fl.SplitContainer(direction="column", items=[fl.SplitItem(content=height), fl.SplitItem(content=attitude),
                                                         fl.SplitItem(content=status)])
    left = fl.SplitContainer(direction="column", items=[fl.SplitItem(proportion=3, content=three_d),
                                                        fl.SplitItem(proportion=2, content=image)])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[fl.SplitItem(proportion=2, content=left),
                                                                       fl.SplitItem(proportion=1, content=right)]))


def main(argv: list[str]) -> int:
    out = Path(argv[0]) if argv else Path(__file__).resolve().parents[1] / "docs" / "foxglove_layout.json"
    out.write_text(layout().to_json() + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
