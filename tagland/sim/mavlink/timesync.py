"""PX4's MAVLink timesync, and how PX4 judges a LANDING_TARGET's `time_usec` with it.

Follows PX4-Autopilot src/lib/timesync/Timesync.cpp (`Timesync::update`, `sync_stamp`) and
src/modules/mavlink/mavlink_receiver.cpp (`handle_message_landing_target`): PX4 sends TIMESYNC
requests (tc1 = 0, ts1 = its boot time in ns, 10 Hz on an onboard link) and answers the peer's;
each reply with a round trip under 10 ms gives an offset sample, remote - local, smoothed
(exponentially here; PX4's filter also tracks skew); after CONVERGENCE_WINDOW = 500 samples the
offset has converged and `sync_stamp(remote_us)` = remote - offset; before that, the arrival time.
The target's stamp then ages in navigator/precland.cpp, which drops it once it is older than
PLD_BTOUT. A stamp in the future is older than anything: PX4's `hrt_elapsed_time` is unsigned.
All times here are the vehicle's clock in seconds unless named _ns / _us.
"""

from __future__ import annotations

MAX_RTT_S = 0.010  # Timesync.hpp MAX_RTT_SAMPLE
CONVERGED_AFTER = 500  # samples before the offset is used (Timesync.hpp CONVERGENCE_WINDOW)
ALPHA = 0.05  # smoothing gain (Timesync.hpp ALPHA_GAIN_INITIAL)


class Px4Timesync:
    def __init__(self) -> None:
        self.offset_s: float | None = None  # remote clock - our clock, smoothed
        self.samples = 0
        self.last_rtt_s: float | None = None
        self.last_sample_s: float | None = None  # the latest raw offset sample

    @property
    def converged(self) -> bool:
        return self.samples >= CONVERGED_AFTER

    def request(self, now: float) -> tuple[int, int]:
        """(tc1, ts1) of our request."""
        return 0, int(now * 1e9)

    def handle(self, tc1: int, ts1: int, now: float) -> tuple[int, int] | None:
        """A TIMESYNC from the peer: returns our reply (tc1, ts1) to a request, else uses the reply."""
        if tc1 == 0:
            return int(now * 1e9), ts1
        rtt = now - ts1 * 1e-9
        self.last_rtt_s = rtt
        if 0.0 <= rtt < MAX_RTT_S:
            sample = tc1 * 1e-9 - (ts1 * 1e-9 + now) / 2.0
            self.last_sample_s = sample
            self.offset_s = sample if self.offset_s is None else ALPHA * sample + (1.0 - ALPHA) * self.offset_s
            self.samples += 1
        return None

    def stamp(self, remote_us: int, now: float) -> float:
        """`sync_stamp`: the remote stamp on our clock once converged, else the arrival time."""
        if self.converged and self.offset_s is not None:
            return remote_us * 1e-6 - self.offset_s
        return now


def landing_target_age(sync: Px4Timesync, time_usec: int, now: float) -> float:
    """How old precland finds a LANDING_TARGET stamped `time_usec` (inf if in the future)."""
    age = now - sync.stamp(time_usec, now)
    return age if age >= 0.0 else float("inf")
