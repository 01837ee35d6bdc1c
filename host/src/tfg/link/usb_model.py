# SPDX-License-Identifier: Apache-2.0
"""What the framing sustains on full-speed USB, in a model (``tfg bench link``).

The model: CDC-ACM bulk IN at full speed (12 Mbit/s). Time runs in 1 ms USB frames; in each,
the host controller fetches up to 19 bulk packets of up to 64 bytes from the device's transmit
buffer (19 x 64 B = 1216 B per frame is what a full-speed bulk pipe gets in practice with the
bus to itself). A short packet (< 64 B) ends the transfer: nothing more moves in that frame.
Telemetry frames enter the device queue at their sample time, whole; the queue holds
LINK_TXQ_TLM_SLOTS telemetry frames (firmware/core/link/link_txq.h), a frame that finds it
full is dropped and counted. This is a model of the bus, not a measurement of one.
"""

from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass

from tfg.link import framing as fr
from tfg.link import messages as m

USB_FRAME_S = 0.001
PACKET_B = 64
PACKETS_PER_FRAME = 19
TLM_SLOTS = 8
"""Telemetry frames the device queue holds (LINK_TXQ_TLM_SLOTS)."""


@dataclass(frozen=True)
class Run:
    """One modelled run: what was offered, carried, dropped, and how late it arrived."""

    seconds: float
    offered_fps: float
    carried_fps: float
    carried_Bps: float
    dropped: int
    max_latency_ms: float
    packets_per_ms: float
    bus_utilisation: float


def state_wire(rng: random.Random) -> bytes:
    """A state frame with plausible values (COBS cost depends on the zero bytes)."""
    s = m.State(
        grasp_state=4,
        mode=0,
        fault_flags=0,
        target_force_mN=5000,
        est_force_mN=4900 + rng.randint(-200, 200),
        ceiling_mN=10000,
        width_um=30000 + rng.randint(-50, 50),
        finger_vel_um_s=[rng.randint(-300, 300), rng.randint(-300, 300)],
        servo_temp_dC=[312, 305],
        goal_pwm=[41, 40],
        tact_sum=[rng.randint(0, 60000), rng.randint(0, 60000)],
        tact_contact_taxels=[40, 38],
        tact_centroid_row_q8=[2000, 2100],
        tact_centroid_col_q8=[1900, 2050],
        slip_score_permille=12,
        last_cmd_seq=7,
        tlm_dropped=0,
    )
    return fr.encode_frame(s.SPEC.id, s.encode(), rng.randint(0, 0xFFFF), rng.getrandbits(32))


def tactile_wires(rng: random.Random, frame_id: int) -> list[bytes]:
    """The 4 chunks of one full tactile frame (2 pads x 16 x 16 counts)."""
    out = []
    for k in range(4):
        counts = [rng.randint(0, 4095) for _ in range(128)]
        c = m.TactileChunk(
            frame_id=frame_id & 0xFFFF,
            t_scan_us=rng.getrandbits(32),
            pad=k // 2,
            row0=8 * (k % 2),
            n_rows=8,
            n_cols=16,
            chunk_index=k,
            n_chunks=4,
            counts=counts,
        )
        out.append(fr.encode_frame(c.SPEC.id, c.encode(), rng.randint(0, 0xFFFF), 0))
    return out


def simulate(
    state_hz: float,
    tactile_hz: float,
    seconds: float = 2.0,
    seed: int = 1,
    saturate: str | None = None,
) -> Run:
    """Run the model; saturate="state"/"tactile": keep the queue full of that frame kind
    (the link's capacity for it) instead of producing at the given rates."""
    rng = random.Random(seed)
    n_ms = int(round(seconds / USB_FRAME_S))
    queue: deque[tuple[float, bytes]] = deque()  # (enqueue time ms, wire bytes)
    head_off = 0  # bytes of queue[0] already sent
    offered = carried = carried_B = dropped = packets = 0
    max_lat = 0.0
    st_acc = tc_acc = 0.0
    scan = 0
    for ms in range(n_ms):
        new: list[bytes] = []
        if saturate is not None:
            # Capacity: more bytes waiting than a USB frame can carry, whatever the queue size.
            backlog = sum(len(w) for _t, w in queue) - head_off
            while backlog < 2 * PACKETS_PER_FRAME * PACKET_B:
                ws = [state_wire(rng)] if saturate == "state" else tactile_wires(rng, scan)
                scan += 1
                for w in ws:
                    queue.append((float(ms), w))
                    offered += 1
                    backlog += len(w)
        else:
            st_acc += state_hz * USB_FRAME_S
            while st_acc >= 1.0:
                st_acc -= 1.0
                new.append(state_wire(rng))
            tc_acc += tactile_hz * USB_FRAME_S
            while tc_acc >= 1.0:
                tc_acc -= 1.0
                new.extend(tactile_wires(rng, scan))
                scan += 1
        for w in new:
            offered += 1
            if len(queue) >= TLM_SLOTS:
                dropped += 1
            else:
                queue.append((float(ms), w))
        for _ in range(PACKETS_PER_FRAME):  # one USB frame's bulk IN packets
            room = PACKET_B
            while room and queue:
                t0, w = queue[0]
                take = min(room, len(w) - head_off)
                head_off += take
                room -= take
                if head_off == len(w):
                    queue.popleft()
                    head_off = 0
                    carried += 1
                    carried_B += len(w)
                    max_lat = max(max_lat, ms + 1 - t0)
            if room == PACKET_B:
                break  # nothing to send
            packets += 1
            if room:
                break  # short packet: the transfer ends, the rest waits for the next frame
    return Run(
        seconds,
        offered / seconds,
        carried / seconds,
        carried_B / seconds,
        dropped,
        max_lat,
        packets / n_ms,
        packets / (n_ms * PACKETS_PER_FRAME),
    )
