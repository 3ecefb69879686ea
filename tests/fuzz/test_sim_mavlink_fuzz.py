"""The MAVLink fuzz against a real `tagland sim --mavlink` process (slow: real time)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from tests.companion.fake_vehicle import free_udp_port
from tests.fuzz import tally
from tests.fuzz.mavlink_client import Client, corpus, mavlink2


@pytest.mark.slow
def test_sim_mavlink_survives_the_fuzz(tmp_path):
    port, out = free_udp_port(), tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tagland.cli.main", "sim", "--mavlink", f"udpin://127.0.0.1:{port}",
         "--max-duration", "12", "--no-video", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env={**os.environ, "COLUMNS": "200"},
    )
    client = Client(("127.0.0.1", port))
    try:
        deadline = time.monotonic() + 30
        while not client.receive(0.2):  # until it serves (the world takes a few seconds to build)
            client.send(client.pack(mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3)))
            assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
        inputs = list(corpus(seed=1))
        for i, (_, data, _) in enumerate(inputs):
            client.send(data)
            if i % 50 == 0:
                client.receive(0.01)  # paced: a burst bigger than the socket buffer is the kernel's drop
        tally.tried("sim --mavlink", len(inputs))
        client.receive(0.5)
        client.send(client.pack(mavlink2.MAVLink_param_request_list_message(1, 1)))
        got = client.receive(1.5)
        kinds = [m.get_type() for m in got]
        assert "HEARTBEAT" in kinds and kinds.count("PARAM_VALUE") >= 4, kinds[:20]
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        client.close()
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    assert stdout == "", stdout  # nothing (pymavlink included) prints onto stdout
    summary = json.loads((out / "summary.json").read_text())
    assert (out / "telemetry.csv").stat().st_size > 0
    report = summary["realtime"]["mavlink_input"]
    if report["internal_errors"]:
        tally.broke("sim --mavlink", str(report["internal_errors"]))
    # 387 of the inputs must be refused; UDP may drop some of a burst before the server reads them
    assert report["internal_errors"] == [] and report["rejected"] > 100
