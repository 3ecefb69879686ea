"""`MavsdkLink._command`: arm / takeoff / land sent again when the answer is lost.

A loaded companion or link can outlast MAVSDK's own resends (~1.5 s) and see TIMEOUT for a
command PX4 did carry out, or will on the next try: the final CI's real-time flight failed
with "PX4 refused takeoff: TIMEOUT". A refusal (DENIED) is never resent."""

from __future__ import annotations

import asyncio
import types

import pytest
from mavsdk.plugins.action import ActionError, ActionResult

from tagland.companion import mavsdk_link
from tagland.companion.mavsdk_link import ACTION_TRIES, MavsdkLink
from tagland.types import FlightMode, VehicleState


@pytest.fixture(autouse=True)
def _no_wait(monkeypatch):
    monkeypatch.setattr(mavsdk_link, "ACTION_RETRY_WAIT_S", 0.0)


def _link(state: VehicleState | None = None):
    return types.SimpleNamespace(events=[], state=lambda: state or VehicleState())


def _action(results: list[ActionResult]):
    """An async MAVSDK action answering `results` in turn (SUCCESS returns)."""
    calls = []

    async def call():
        result = results[min(len(calls), len(results) - 1)]
        calls.append(result)
        if result is not ActionResult.SUCCESS:
            raise ActionError(result, "takeoff()")
    return call, calls


def _run(link, call, done=lambda vs: False):
    return asyncio.run(MavsdkLink._command(link, call, "takeoff", done=done))


@pytest.mark.parametrize("lost", [ActionResult.TIMEOUT, ActionResult.BUSY])
def test_a_lost_answer_is_sent_again_until_it_is_accepted(lost):
    link = _link()
    call, calls = _action([lost] * (ACTION_TRIES - 1) + [ActionResult.SUCCESS])
    _run(link, call)
    assert len(calls) == ACTION_TRIES
    assert [text for _, text in link.events] == [f"takeoff: {lost.name}, sent again ({k} of {ACTION_TRIES})"
                                                 for k in range(2, ACTION_TRIES + 1)]


def test_an_answer_lost_every_time_raises_after_the_last_try():
    call, calls = _action([ActionResult.TIMEOUT])
    with pytest.raises(ActionError) as err:
        _run(_link(), call)
    assert err.value.result is ActionResult.TIMEOUT and len(calls) == ACTION_TRIES


@pytest.mark.parametrize("refusal", [ActionResult.COMMAND_DENIED, ActionResult.COMMAND_DENIED_NOT_LANDED,
                                     ActionResult.FAILED])
def test_a_refusal_is_never_sent_again(refusal):
    call, calls = _action([refusal, ActionResult.SUCCESS])
    with pytest.raises(ActionError):
        _run(_link(), call)
    assert len(calls) == 1


def test_a_command_the_telemetry_shows_done_is_not_sent_again():
    link = _link(VehicleState(armed=True, mode=FlightMode.TAKEOFF))
    call, calls = _action([ActionResult.TIMEOUT, ActionResult.SUCCESS])
    _run(link, call, done=lambda vs: vs.mode is FlightMode.TAKEOFF)
    assert len(calls) == 1
    assert link.events[-1][1] == "takeoff: TIMEOUT, but telemetry shows it done"
