# SPDX-License-Identifier: Apache-2.0
"""What the framing sustains on full-speed USB, in a model (``tfg bench link``).

The model: CDC-ACM bulk IN at full speed (12 Mbit/s). Time runs in 1 ms USB frames; in each,
the host controller fetches up to 19 bulk packets of up to 64 bytes from the device's transmit
buffer (19 x 64 B = 1216 B per frame is what a full-speed bulk pipe gets in practice with the
bus to itself). A short packet (< 64 B) ends the transfer: nothing more moves in that frame.
Telemetry frames enter the device queue at their sample time, whole; the queue holds
LINK_TXQ_TLM_SLOTS telemetry frames (firmware/core/link/link_txq.h), a frame that finds it
full is dropped and counted. This is a model of the bus, not a measurement of one.

The one place for the link's size arithmetic (overhead per frame, COBS worst case, the sizes of
the state frame and the tactile chunk) and its capacity on full-speed USB. ``tfg bench link``
prints both; ``python -m tfg.link.budget`` is an alias of ``tfg bench link --model-only``.
"""

from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass

from tfg.link import framing as fr
from tfg.link import messages as m

USB_FRAME_S = 0.001
"""Length of one full-speed USB frame (s)."""
PACKET_B = 64
"""Largest full-speed bulk packet (bytes)."""
PACKETS_PER_FRAME = 19
"""Bulk packets the host controller fetches per USB frame with the bus to itself (count)."""
USB_FS_BULK_MAX_BPS = PACKETS_PER_FRAME * PACKET_B * round(1 / USB_FRAME_S)
"""Full-speed bulk ceiling: 19 packets x 64 bytes per 1 ms USB frame (bytes/s)."""
USB_FS_PLANNING_BPS = 1_000_000
"""Derated planning figure (bytes/s), not a capacity: what the C-side model test
(firmware/tests/core/link/test_link_txq.c) drains, 1000 bytes per 1 ms step, leaving ~18 % of
the bus ceiling for host controller scheduling and OUT traffic. Capacities come from simulate()."""
TLM_SLOTS = 8
"""Telemetry frames the device queue holds (LINK_TXQ_TLM_SLOTS)."""

TACTILE_PADS = 2
"""Tactile pads on the gripper (count)."""
TACTILE_ROWS = TACTILE_COLS = 16
"""Taxel rows and columns of one pad (count)."""
TACTILE_TAXELS = TACTILE_PADS * TACTILE_ROWS * TACTILE_COLS
"""Taxels in a full tactile frame: 2 pads x 16 x 16 (count)."""
CHUNK_TAXELS = m.TactileChunk.SPEC.tail.max_count
"""Taxels one tactile_chunk carries (count, 128: 8 rows of one pad)."""
TACTILE_CHUNKS = -(-TACTILE_TAXELS // CHUNK_TAXELS)
"""Chunks of one full tactile frame (count)."""
ONE_COBS_BYTE_MAX_PAYLOAD = 254 - fr.HEADER_LEN - fr.CRC_LEN
"""Longest payload whose frame COBS lengthens by exactly one byte (bytes, 241)."""


def frame_overhead(n_payload: int) -> int:
    """Worst-case bytes a frame adds to a payload of n_payload bytes: header, CRC, COBS, 0x00.

    COBS adds exactly 1 byte while header + payload + CRC is at most 254 bytes (zeros are
    replaced, not added to), and ceil(n / 254) beyond that.
    """
    return fr.wire_max_len(n_payload) - n_payload


def wire_len(cls: type[m.Message], n_tail: int | None = None) -> int:
    """Worst-case wire bytes of one message frame; n_tail elements in its tail (None: most)."""
    spec = cls.SPEC
    tail = 0
    if spec.tail is not None:
        tail = spec.tail_elem * (spec.tail.max_count if n_tail is None else n_tail)
    return fr.wire_max_len(spec.min_len + tail)


def sizes() -> dict[str, int]:
    """Worst-case frame sizes on the wire (bytes), keyed as in ``tfg bench link --json``."""
    chunk = wire_len(m.TactileChunk)
    return {
        "per_frame_B_payload_le_241": frame_overhead(ONE_COBS_BYTE_MAX_PAYLOAD),
        "per_frame_B_worst": frame_overhead(m.MAX_PAYLOAD),
        "longest_frame_B": fr.MAX_WIRE,
        "state_frame_B": wire_len(m.State),
        "tactile_chunk_B": chunk,
        "tactile_frame_B": TACTILE_CHUNKS * chunk,
    }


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
    """The TACTILE_CHUNKS chunks of one full tactile frame (2 pads x 16 x 16 counts)."""
    rows = CHUNK_TAXELS // TACTILE_COLS
    per_pad = TACTILE_ROWS // rows
    out = []
    for k in range(TACTILE_CHUNKS):
        counts = [rng.randint(0, 4095) for _ in range(CHUNK_TAXELS)]
        c = m.TactileChunk(
            frame_id=frame_id & 0xFFFF,
            t_scan_us=rng.getrandbits(32),
            pad=k // per_pad,
            row0=rows * (k % per_pad),
            n_rows=rows,
            n_cols=TACTILE_COLS,
            chunk_index=k,
            n_chunks=TACTILE_CHUNKS,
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
