"""docs/images/foxglove.png: a flight.mcap in Foxglove Studio with docs/foxglove_layout.json's panels.

    python tools/foxglove_screenshot.py runs/X/flight.mcap [--at 19] [--out docs/images/foxglove.png]

Needs, besides the venv: Chromium (`apt-get install chromium`) and, in --npm DIR (default
/tmp/foxglove-npm), Foxglove Studio's last open-source web build and what drives it:
`npm pack @foxglove/studio-base@1.48.0 react@18.2.0 react-dom@18.2.0` unpacked there as
studio-base/, react/, react-dom/, and `npm install --prefix DIR puppeteer-core@22`.
Studio 1.48 reads an older layout format than today's Foxglove, so the panels of
docs/foxglove_layout.json are translated (`legacy_layout`): split containers become its mosaic
tree, ThreeDee -> 3D, Image -> ImageViewPanel (the 2D image panel with annotation topics).
The log is served on loopback with HTTP ranges (Studio's remote-file source reads it in pieces).
"""

from __future__ import annotations

import argparse
import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PANEL_TYPES = {"ThreeDee": "3D", "Image": "ImageViewPanel", "Plot": "Plot", "RawMessages": "RawMessages"}


def legacy_panel(panel: dict) -> dict:
    """One panel's config in Studio 1.48's keys."""
    kind, cfg = panel["panelType"], panel.get("config", {})
    if kind == "ThreeDee":
        return {"followTf": cfg.get("followTf"), "followMode": cfg.get("followMode", "follow-position"),
                "cameraState": {"distance": 8, "perspective": True, "phi": 30, "thetaOffset": 40,
                                "targetOffset": [0, 0, 0], "target": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
                                "fovy": 45, "near": 0.2, "far": 5000},
                "scene": {}, "transforms": {}, "publish": {}, "topics": {"/scene": {"visible": True}},
                "layers": {"grid": {"layerId": "foxglove.Grid", "visible": True, "frameLocked": True, "label": "Grid",
                                    "instanceId": "grid", "frameId": cfg.get("fixedFrame", "map"), "size": 30,
                                    "divisions": 30, "lineWidth": 1, "color": "#248eff80", "position": [0, 0, 0],
                                    "rotation": [0, 0, 0], "order": 1}}}
    if kind == "Image":
        mode = cfg.get("imageMode", {})
        return {"cameraTopic": mode.get("imageTopic"), "enabledMarkerTopics": list(mode.get("annotations", {})),
                "synchronize": False, "transformMarkers": False, "mode": "fit"}
    if kind == "Plot":
        return {"paths": [{"value": p["value"], "enabled": True, "timestampMethod": "receiveTime"} for p in cfg["paths"]],
                "showLegend": True, "isSynced": True, "xAxisVal": "timestamp", "showXAxisLabels": True,
                "showYAxisLabels": True, "legendDisplay": "floating", "showPlotValuesInLegend": True}
    if kind == "RawMessages":
        return {"topicPath": cfg["topicPath"], "diffTopicPath": "", "diffMethod": "custom", "diffEnabled": False,
                "showFullMessageForDiff": False}
    raise ValueError(f"no Studio 1.48 panel for {kind}")


def legacy_layout(layout: dict) -> dict:
    """A Foxglove layout (docs/foxglove_layout.json) as Studio 1.48's LayoutData."""
    config: dict[str, dict] = {}

    def node(content: dict):
        if content["type"] == "panel":
            pid = f"{PANEL_TYPES[content['panelType']]}!{len(config)}"
            config[pid] = legacy_panel(content)
            return pid
        items = content["items"]  # a split: Studio's mosaic is binary, so nest the rest to the right
        first, rest = items[0], items[1:]
        total = sum(i.get("proportion", 1) for i in items)
        head = node(first["content"])
        second = node(rest[0]["content"]) if len(rest) == 1 else node({**content, "items": rest})
        return {"direction": content["direction"], "first": head, "second": second,
                "splitPercentage": 100.0 * first.get("proportion", 1) / total}

    tree = node(layout["content"])
    return {"configById": config, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1}, "layout": tree}


class _RangeHandler(http.server.SimpleHTTPRequestHandler):
    """Static files with single `Range: bytes=a-b` requests answered 206."""

    def send_head(self):
        self._left = None
        path, rng = self.translate_path(self.path), self.headers.get("Range")
        m = re.match(r"bytes=(\d+)-(\d*)$", rng or "")
        if m is None or not os.path.isfile(path):
            return super().send_head()
        size = os.path.getsize(path)
        a, b = int(m.group(1)), min(int(m.group(2) or size - 1), size - 1)
        f = open(path, "rb")
        f.seek(a)
        self.send_response(206)
        self.send_header("Content-Type", self.guess_type(path))
        self.send_header("Content-Range", f"bytes {a}-{b}/{size}")
        self.send_header("Content-Length", str(b - a + 1))
        self.end_headers()
        self._left = b - a + 1
        return f

    def copyfile(self, src, dst):
        if self._left is None:
            return super().copyfile(src, dst)
        while self._left > 0:
            chunk = src.read(min(1 << 16, self._left))
            if not chunk:
                break
            dst.write(chunk)
            self._left -= len(chunk)

    def end_headers(self):
        self.send_header("Accept-Ranges", "bytes")
        super().end_headers()

    def log_message(self, *args):
        pass


class _Server(http.server.ThreadingHTTPServer):
    def handle_error(self, request, client_address):
        if not isinstance(sys.exc_info()[1], (ConnectionResetError, BrokenPipeError)):  # the browser closing
            super().handle_error(request, client_address)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mcap", type=Path)
    ap.add_argument("--at", type=float, default=19.0, help="flight time shown, s")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "foxglove.png")
    ap.add_argument("--npm", type=Path, default=Path("/tmp/foxglove-npm"))
    ap.add_argument("--wait", type=int, default=40, help="seconds to let Studio load before the screenshot")
    a = ap.parse_args(argv)
    layout = legacy_layout(json.loads((ROOT / "docs" / "foxglove_layout.json").read_text()))
    here = Path(__file__).resolve().parent / "foxglove_screenshot"
    with tempfile.TemporaryDirectory(prefix="tagland-foxglove-") as d:
        site = Path(d)
        for name in ("studio-base", "react", "react-dom"):
            os.symlink(a.npm / name, site / name)
        shutil.copy(a.mcap, site / "flight.mcap")
        shutil.copy(here / "index.html", site / "index.html")
        (site / "layout.js").write_text(f"self.TAGLAND_LAYOUT = {json.dumps(layout)};\n")
        shutil.copy(here / "boot.js", site / "boot.js")
        server = _Server(("127.0.0.1", 0), functools.partial(_RangeHandler, directory=str(site)))
        threading.Thread(target=server.serve_forever, daemon=True).start()
        base = f"http://127.0.0.1:{server.server_address[1]}"
        ns = round(a.at * 1e9)  # the log's times count from 0, so Studio shows them as 1970-01-01
        s, ns = divmod(ns, 10**9)
        url = (f"{base}/index.html?ds=remote-file&ds.url={base}/flight.mcap&layoutId=tagland"
               f"&time=1970-01-01T00:{s // 60:02d}:{s % 60:02d}.{ns:09d}Z")
        env = {**os.environ, "NODE_PATH": str(a.npm / "node_modules")}
        subprocess.run(["node", str(here / "shot.js"), url, str(a.out), str(a.wait)], check=True, env=env)
        server.shutdown()
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
