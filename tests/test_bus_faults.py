# SPDX-License-Identifier: Apache-2.0
"""10,000 bus cycles with wire faults: nothing corrupt accepted, every fault seen, fast recovery."""

from __future__ import annotations

from hil_sim.faults import ALL_KINDS, MISSING_SERVO
from hil_sim.scenarios.fault_campaign import run_fault_campaign


def test_ten_thousand_cycles_with_injected_faults(firmware_lib):
    report = run_fault_campaign(cycles=10_000, baud_bps=2_000_000, p_fault=0.05, seed=1)
    print(report.render())
    assert set(report.faults_by_kind) == set(ALL_KINDS)
    assert report.faults > 400
    assert report.samples_checked > 19_000
    assert report.undetected_corruptions == []
    assert report.unreported_faults == []
    assert report.slow_recoveries == []
    assert report.worst_recovery_cycles <= 3


def test_campaign_checker_catches_a_firmware_that_accepts_corrupt_data(firmware_lib,
                                                                       monkeypatch):
    # Sabotage the truth the checker compares against: if every sample now
    # looks foreign, the checker must say so (it is not a check that cannot fail).
    from hil_sim.scenarios import fault_campaign

    real = fault_campaign._true_replies
    monkeypatch.setattr(fault_campaign, "_true_replies",
                        lambda rig: {k: [(t, tuple(x + 1 for x in f)) for t, f in v]
                                     for k, v in real(rig).items()})
    report = fault_campaign.run_fault_campaign(cycles=200, p_fault=0.0)
    assert len(report.undetected_corruptions) == report.samples_checked > 300


def test_every_missing_servo_is_charged_to_that_servo_at_a_high_fault_rate(firmware_lib):
    """At p_fault 0.3 most missing servos are back before the cycle's retries end; the
    firmware must still count a lost reply for that very servo."""
    report = run_fault_campaign(cycles=2000, p_fault=0.3, seed=1)
    assert report.faults_by_kind[MISSING_SERVO] > 80
    assert report.unreported_faults == []
    assert report.undetected_corruptions == []


def test_campaign_checker_catches_a_firmware_that_does_not_name_the_missing_servo(
        firmware_lib, monkeypatch):
    # Hide the per-servo count from the checker: the missing servos are then unreported,
    # though other counters still move (the check is per servo, not "anything changed").
    from hil_sim import lockstep

    real = lockstep.Firmware.feedback

    def without_count(self, index):
        fb = real(self, index)
        fb.replies_lost = 0
        return fb

    monkeypatch.setattr(lockstep.Firmware, "feedback", without_count)
    report = run_fault_campaign(cycles=600, p_fault=0.3, seed=1)
    missing = report.faults_by_kind[MISSING_SERVO]
    charged = missing - len(report.unobservable_faults)
    assert missing > 20
    assert [f.kind for f in report.unreported_faults] == [MISSING_SERVO] * charged
