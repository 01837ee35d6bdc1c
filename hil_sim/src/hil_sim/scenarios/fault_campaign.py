# SPDX-License-Identifier: Apache-2.0
"""Thousands of bus cycles with injected wire faults, checked against the truth.

Three questions, answered from the simulator's side of the wire:
- undetected corruption: every feedback sample the firmware accepted must equal,
  field for field, a status packet a servo really sent (before the fault
  injector touched it);
- every fault reported: each injected fault must show up in the firmware's
  error counters (bad packet, timeout, error status) or events while it lasts;
  a missing servo must show up as that servo's own lost replies (``replies_lost``
  of its feedback), not only as some counter moving. A servo that is off the bus
  only while the firmware asks the other one cannot be seen by any firmware: such
  faults are counted apart as unobservable;
- recovery: after each fault ends, a cycle with feedback from both servos
  must follow within ``recovery_cycles`` cycles.
"""

from __future__ import annotations

import bisect
import math
import struct
from dataclasses import dataclass, field

from hil_sim.bus_rig import BusRig
from hil_sim.faults import ALL_KINDS, MISSING_SERVO, FaultInjector, InjectedFault
from hil_sim.scenarios.servo_pair import make_servo_pair, run_cfg
from tfg.dxl import protocol2 as p2

MS = 1_000_000  # ns
_FEEDBACK = struct.Struct("<hhiiB")  # PWM, load, velocity, position, temperature: 13 B


@dataclass
class CampaignReport:
    """Outcome of a fault campaign (counts; times in us of simulated time)."""

    cycles: int
    faults: int
    faults_by_kind: dict[str, int]
    samples_checked: int
    undetected_corruptions: list[str] = field(default_factory=list)
    unreported_faults: list[InjectedFault] = field(default_factory=list)
    unobservable_faults: list[InjectedFault] = field(default_factory=list)
    slow_recoveries: list[tuple[InjectedFault, int]] = field(default_factory=list)
    worst_recovery_cycles: int = 0
    stats: dict[str, int] = field(default_factory=dict)

    def render(self) -> str:
        kinds = ", ".join(f"{k} {n}" for k, n in sorted(self.faults_by_kind.items()))
        return "\n".join([
            f"{self.cycles} bus cycles, {self.faults} injected faults ({kinds})",
            f"feedback samples checked against the servos' true replies: {self.samples_checked}",
            f"undetected corruptions: {len(self.undetected_corruptions)}",
            f"faults not reported by the firmware: {len(self.unreported_faults)}",
            f"missing-servo faults no firmware could see (servo not asked while off the bus): "
            f"{len(self.unobservable_faults)}",
            f"worst recovery: {self.worst_recovery_cycles} cycles after the fault ended "
            f"({len(self.slow_recoveries)} slower than the limit)",
            f"firmware counters: {self.stats}",
        ])


def run_fault_campaign(cycles: int = 10_000, baud_bps: int = 2_000_000, p_fault: float = 0.05,
                       seed: int = 1, kinds: tuple[str, ...] = ALL_KINDS,
                       recovery_cycles: int = 3) -> CampaignReport:
    """Bring the pair up cleanly, then run ``cycles`` 1 kHz cycles with faults injected."""
    bus = make_servo_pair()
    rig = BusRig(bus, keep_wire=True)
    rig.start(run_cfg(rig.fw, baud_bps))
    while rig.fw.state != "RUNNING" and rig.now_ns < 5000 * MS:
        rig.run_for(MS)
    if rig.fw.state != "RUNNING":
        raise RuntimeError("bus did not come up before the campaign")
    rig.fw.events()
    faults = FaultInjector(seed=seed, p_fault=p_fault, kinds=kinds)
    rig.faults = faults

    # Per 1 ms step: time, error evidence so far, good cycles so far, and per servo its
    # lost replies so far.
    steps: list[tuple[int, int, int, tuple[int, int]]] = []
    accepted: list[tuple[int, int, tuple]] = []  # (servo id, t_us, fields)
    last_t = [None, None]
    t0 = rig.now_ns
    n_events = 0
    for k in range(cycles):
        # Keep the feedback changing every cycle, so a stale or corrupt sample
        # can never pass for a true one by accident.
        pwm = int(300 * math.sin(2 * math.pi * k / 400))
        rig.fw.calib_drive(pwm, -pwm)
        rig.run_until(t0 + (k + 1) * MS)
        st = rig.fw.stats()
        n_events += len(rig.fw.events())
        evidence = st.rx_errors + st.timeouts + st.dev_errors + n_events
        fbs = [rig.fw.feedback(i) for i in range(2)]
        steps.append((rig.now_ns, evidence, st.cycles_ok, (fbs[0].replies_lost,
                                                           fbs[1].replies_lost)))
        for i, servo_id in enumerate((1, 2)):
            fb = fbs[i]
            if fb.valid and fb.t_us != last_t[i]:
                last_t[i] = fb.t_us
                accepted.append((servo_id, fb.t_us, (fb.present_pwm, fb.present_load,
                                                     fb.present_velocity, fb.present_position,
                                                     fb.present_temp_C)))

    report = CampaignReport(cycles=cycles, faults=len(faults.log), faults_by_kind={},
                            samples_checked=len(accepted), stats=rig.fw.stats().as_dict())
    for f in faults.log:
        report.faults_by_kind[f.kind] = report.faults_by_kind.get(f.kind, 0) + 1
    _check_samples(rig, accepted, report)
    _check_faults(faults.log, steps, recovery_cycles, report)
    _set_aside_unobservable(rig, report)
    return report


def _true_replies(rig: BusRig) -> dict[int, list[tuple[int, tuple]]]:
    """Every clean feedback reply per servo: (t_us of its last byte, fields)."""
    out: dict[int, list[tuple[int, tuple]]] = {1: [], 2: []}
    for rec in rig.wire:
        if not rec.replies:
            continue
        dec = p2.Decoder()
        data = bytes(b for b, _ in rec.replies)
        for item, end in dec.feed(data):
            if isinstance(item, p2.Packet) and len(item.params) == _FEEDBACK.size:
                out.setdefault(item.id, []).append(
                    (rec.replies[end][1] // 1000, _FEEDBACK.unpack(item.params)))
    return out


def _check_samples(rig: BusRig, accepted, report: CampaignReport) -> None:
    truth = _true_replies(rig)
    for servo_id, t_us, fields in accepted:
        # The sample must be one this servo sent within the last few cycles.
        candidates = {f for t, f in truth.get(servo_id, []) if t_us - 5000 <= t <= t_us + 5}
        if fields not in candidates:
            report.undetected_corruptions.append(f"servo {servo_id} at {t_us} us: {fields}")


def _check_faults(log: list[InjectedFault], steps, recovery_cycles: int,
                  report: CampaignReport) -> None:
    times = [t for t, _, _, _ in steps]
    starts = sorted(f.t_start_ns for f in log)
    for f in log:
        i0 = _step_at(times, f.t_start_ns)
        i1 = _step_at(times, f.t_end_ns)
        before = steps[i0 - 1][1] if i0 > 0 else 0
        # Evidence may land in the cycle after the fault (a timeout expires late).
        after = steps[min(i1 + 1, len(steps) - 1)][1]
        if f.kind == MISSING_SERVO:
            # Its own servo's count of lost replies, not evidence another fault left.
            k = (1, 2).index(f.servo_id)
            before = steps[i0 - 1][3][k] if i0 > 0 else 0
            after = steps[min(i1 + 1, len(steps) - 1)][3][k]
        if after == before:
            report.unreported_faults.append(f)
        # Recovery: a cycle with feedback from both servos after the fault ended.
        ok_at_end = steps[i1][2]
        for extra in range(1, len(steps) - i1):
            if steps[i1 + extra][2] > ok_at_end:
                # A fault that began before this recovery takes over: it is judged
                # from its own end, not charged to this one.
                if _fault_between(starts, f.t_end_ns, times[i1 + extra]):
                    break
                report.worst_recovery_cycles = max(report.worst_recovery_cycles, extra)
                if extra > recovery_cycles:
                    report.slow_recoveries.append((f, extra))
                break


def _set_aside_unobservable(rig: BusRig, report: CampaignReport) -> None:
    """Move the missing-servo faults during which nothing asked that servo out of the
    unreported list: the servo was silent only where no reply of it was due."""
    starts = [rec.t_request_ns for rec in rig.wire]
    still = []
    for f in report.unreported_faults:
        if f.kind != MISSING_SERVO:
            still.append(f)
            continue
        # The request that ends the fault is the last one starting before its end; the
        # servo is back on the bus for it.
        lo = bisect.bisect_left(starts, f.t_start_ns)
        hi = bisect.bisect_right(starts, f.t_end_ns) - 1
        asked = any(_asks(rig.wire[j].request, f.servo_id) for j in range(lo, hi))
        (still if asked else report.unobservable_faults).append(f)
    report.unreported_faults = still


def _asks(request: bytes, servo_id: int) -> bool:
    """Whether a request packet expects a status from servo_id."""
    target, inst = request[4], request[7]
    if target == servo_id:
        return True
    if target != 0xFE:
        return False
    if inst == p2.SYNC_READ:
        return servo_id in request[12:-2]  # after address and length, before the CRC
    return inst == p2.PING


def _fault_between(starts: list[int], t0_ns: int, t1_ns: int) -> bool:
    i = bisect.bisect_right(starts, t0_ns)
    return i < len(starts) and starts[i] < t1_ns


def _step_at(times: list[int], t_ns: int) -> int:
    """Index of the 1 ms step whose interval contains t_ns."""
    lo, hi = 0, len(times) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if times[mid] < t_ns:
            lo = mid + 1
        else:
            hi = mid
    return lo
