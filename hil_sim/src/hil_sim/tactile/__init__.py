# SPDX-License-Identifier: Apache-2.0
"""Simulated FlexiTac-style tactile pads and the harness that runs the firmware's tactile code.

Plant-side API (no firmware needed)::

    from hil_sim.tactile import Contact, PadParams, TactilePad
    pad = TactilePad(PadParams(), seed=0)
    counts = pad.frame(Contact(force_N=2.0, row_mm=15, col_mm=15), t_s=0.01)  # uint16 (16, 16)
    one = pad.sample(row=3, col=4, t_s=0.0101)   # what the scan reads at that instant

Firmware side: ``hil_sim.tactile.fwlib`` (ctypes: TactProc, TactLockstep, FirmwareTactile) and
``python -m hil_sim.tactile.evaluate`` (the numbers in hil_sim/TACTILE_RESULTS.md).
In the whole firmware: ``hil_sim.tactile.plant_feed`` renders the gripper plant's pad
contacts into its ADC (``PlantRig`` does this by default) and ``python -m
hil_sim.tactile.loop`` measures scan rate, onset-to-CONTACT latency and the held sum there.
"""

from hil_sim.tactile.contact import Contact, pressure_map
from hil_sim.tactile.pad import PadPair, TactilePad
from hil_sim.tactile.params import PadFaults, PadParams

__all__ = ["Contact", "PadFaults", "PadPair", "PadParams", "TactilePad", "pressure_map"]
