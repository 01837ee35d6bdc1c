# SPDX-License-Identifier: Apache-2.0
"""The link on full-speed USB (tfg.link.usb_model, the one model): per-frame overhead as
measured on real frames, frame sizes, the packet-level capacity, the 1 kHz state + 100 Hz full
tactile mix, and `python -m tfg.link.budget` as an alias of `tfg bench link --model-only`."""

from __future__ import annotations

import json
import random

from tfg.cli.main import main as tfg
from tfg.link import budget as bu
from tfg.link import framing as fr
from tfg.link import messages as m
from tfg.link import usb_model as um


def test_overhead_is_15_bytes_up_to_241_byte_payloads() -> None:
    rng = random.Random(9)
    assert um.ONE_COBS_BYTE_MAX_PAYLOAD == 241
    for n in range(0, 242):
        for _ in range(5):
            payload = bytes(rng.choice((0, rng.randrange(256))) for _ in range(n))
            wire = fr.encode_frame(0x80, payload, rng.randrange(65536), rng.randrange(2**32))
            assert len(wire) - n == 15 == um.frame_overhead(n)


def test_worst_case_bound_holds_and_is_reached() -> None:
    rng = random.Random(10)
    worst = 0
    for n in (242, 300, m.MAX_PAYLOAD):
        for _ in range(50):
            payload = bytes(rng.randrange(1, 256) for _ in range(n))
            wire = fr.encode_frame(0x81, payload, 0x0101, 0x01010101, flags=1)
            assert len(wire) <= n + um.frame_overhead(n)
            worst = max(worst, len(wire) - n)
    assert worst == um.frame_overhead(m.MAX_PAYLOAD) == 16


def test_state_and_tactile_frames_have_the_expected_size() -> None:
    s = um.sizes()
    assert s["state_frame_B"] == um.wire_len(m.State) == len(m.State().encode()) + 15 == 79
    rng = random.Random(4)
    chunks = um.tactile_wires(rng, 0)
    assert len(chunks) == um.TACTILE_CHUNKS == 4
    assert all(len(w) <= s["tactile_chunk_B"] == 284 for w in chunks)
    assert s["tactile_frame_B"] == 4 * 284
    assert len(um.state_wire(rng)) <= s["state_frame_B"]
    assert s["longest_frame_B"] == fr.MAX_WIRE == 336


def test_capacity_is_the_bus_ceiling_and_above_the_derated_planning_figure() -> None:
    st = um.simulate(0, 0, 0.2, saturate="state")
    tc = um.simulate(0, 0, 0.2, saturate="tactile")
    for run in (st, tc):
        assert run.packets_per_ms == um.PACKETS_PER_FRAME and run.bus_utilisation == 1.0
        assert um.USB_FS_PLANNING_BPS < run.carried_Bps <= um.USB_FS_BULK_MAX_BPS == 1_216_000
    assert st.carried_fps == st.carried_Bps / um.sizes()["state_frame_B"]


def test_one_state_frame_per_ms_takes_one_full_and_one_short_packet() -> None:
    run = um.simulate(1000, 0, 0.1)
    assert run.packets_per_ms == 2.0 and run.dropped == 0 and run.max_latency_ms == 1.0


def test_1khz_state_and_100hz_tactile_fit_full_speed_usb() -> None:
    run = um.simulate(1000, 100, 0.5)
    assert run.dropped == 0 and run.max_latency_ms <= 2.0
    # The rate accumulators start empty: the first tactile frame comes after 10 ms, so at
    # most one frame's chunks are missing from the count.
    full = 1000 + 100 * um.TACTILE_CHUNKS
    assert full - um.TACTILE_CHUNKS / 0.5 <= run.offered_fps <= full
    assert run.bus_utilisation < 0.25  # 4x headroom in packet slots


def test_budget_alias_prints_what_bench_link_model_only_prints(capsys) -> None:
    args = ["--seconds", "0.2", "--json"]
    assert bu.main(args) == 0
    alias = capsys.readouterr().out
    assert tfg(["bench", "link", "--model-only", *args]) == 0
    assert alias == capsys.readouterr().out
    out = json.loads(alias)
    assert out["overhead"]["state_frame_B"] == 79 and "host_decoder" not in out


def test_budget_alias_fails_when_the_mix_does_not_fit(capsys) -> None:
    assert bu.main(["--state-hz", "20000", "--seconds", "0.2"]) == 1
    assert "DOES NOT FIT" in capsys.readouterr().out
