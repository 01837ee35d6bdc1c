# SPDX-License-Identifier: Apache-2.0
"""The gripper plant's contacts on the tactile pads, fed to the whole firmware's ADC.

``PlantTactile(plant, fw)`` observes a ``hil_sim.plant.GripperPlant``: every
``refresh_s`` of plant time it takes both pads' contact patches
(``GripperPlant.contact_for_tactile``: normal force, patch centre and size, the
object's curvature and modulus, slip), renders them with the pad model
(``hil_sim.tactile.PadPair``: pressure, film nonlinearity, hysteresis, noise,
crosstalk, drift, faults) and sets the result as the analog maps the firmware's
scan reads (``FirmwareTactile.set_maps``). The plant steps inside the
firmware's advance (at each bus cycle), so the maps follow the contact within a
bus period.

Frames: plant pad u (across the finger) is the tactile column axis, v (along it,
+ to the fingertip) the row axis; both origins at the pad centre. Plant finger 1
is pad 0, finger 2 pad 1.
"""

from __future__ import annotations

import math

from hil_sim.plant.tactile_contact import PadContact
from hil_sim.tactile.contact import Contact
from hil_sim.tactile.fwlib import FirmwareTactile
from hil_sim.tactile.pad import PadPair
from hil_sim.tactile.params import PadFaults, PadParams

#: Pressure skew on the leading edge of a sliding contact (unitless, see Contact.tilt).
SLIP_TILT = 0.2
#: Smallest patch extent handed to the pad model (mm): a line contact still has a width.
MIN_PATCH_MM = 0.5


def pad_contact_to_tactile(pc: PadContact, p: PadParams) -> Contact | None:
    """The pad model's contact for one plant pad contact (None without contact)."""
    if not pc.in_contact or pc.normal_force_N <= 0.0:
        return None
    row_mm = 0.5 * (p.rows - 1) * p.pitch_mm + pc.centre_v_m * 1e3
    col_mm = 0.5 * (p.cols - 1) * p.pitch_mm + pc.centre_u_m * 1e3
    tilt = math.copysign(SLIP_TILT, pc.slip_velocity_m_s) if pc.slip_velocity_m_s else 0.0
    e_kPa = pc.object_modulus_Pa / 1e3
    round_patch = pc.shape == "ellipse" and math.isclose(pc.size_u_m, pc.size_v_m, rel_tol=1e-6)
    if round_patch and math.isfinite(pc.curvature_radius_m):
        # A sphere: the pad model makes its own Hertz patch from force, radius and moduli.
        return Contact(
            shape="sphere",
            force_N=pc.normal_force_N,
            row_mm=row_mm,
            col_mm=col_mm,
            radius_mm=pc.curvature_radius_m * 1e3,
            E_kPa=e_kPa,
            tilt=tilt,
            tilt_dir=(1.0, 0.0),
        )
    size = (max(pc.size_v_m * 1e3, MIN_PATCH_MM), max(pc.size_u_m * 1e3, MIN_PATCH_MM))
    return Contact(
        shape="box",
        force_N=pc.normal_force_N,
        row_mm=row_mm,
        col_mm=col_mm,
        size_mm=size,
        E_kPa=e_kPa,
        tilt=tilt,
        tilt_dir=(1.0, 0.0),
    )


class PlantTactile:
    """Both pads of a plant rendered into the firmware's tactile ADC as time goes.

    plant: a ``GripperPlant``; fw: the ``lockstep.Firmware`` it is coupled to;
    params: the pad model (default ``PadParams()``, drift on); seed: the pads' spread and
    noise; refresh_s: plant time between two looks at the contacts, rendered when they
    changed (s); rest_refresh_s: rendered at least this often while they stay the same
    (fresh noise; at rest or in a steady hold); faults: per pad.
    """

    def __init__(
        self,
        plant,
        fw,
        params: PadParams | None = None,
        seed: int = 0,
        refresh_s: float = 1e-3,
        faults: tuple[PadFaults | None, PadFaults | None] = (None, None),
        rest_refresh_s: float = 4e-3,
    ) -> None:
        self.plant = plant
        self.fw_tactile = FirmwareTactile(fw)
        self.pads = PadPair(params, seed)
        self.params = self.pads.pads[0].p
        for pad, f in zip(self.pads.pads, faults, strict=True):
            if f is not None:
                pad.set_faults(f)
        self.refresh_ns = max(1000, int(round(refresh_s * 1e9)))
        self.rest_refresh_ns = max(self.refresh_ns, int(round(rest_refresh_s * 1e9)))
        self._next_ns = 0
        self._rest_due_ns = 0
        self._last: tuple | None = None  # contacts of the last rendering
        self.renders = 0
        plant.add_observer(self._on_step)

    def set_faults(self, pad: int, faults: PadFaults) -> None:
        """Inject (or clear with PadFaults()) faults on pad 0 or 1 from the next rendering."""
        self.pads.pads[pad].set_faults(faults)

    def contacts(self) -> tuple[Contact | None, Contact | None]:
        """The pad model's contacts for the plant's present state."""
        tc = self.plant.contact_for_tactile()
        return tuple(pad_contact_to_tactile(pc, self.params) for pc in tc.pads)

    def render(self, contacts: tuple | None = None) -> None:
        """Render both pads now (for contacts, default the plant's) and hand the maps over."""
        t_s = self.plant.now_ns * 1e-9
        cts = self.contacts() if contacts is None else contacts
        self.fw_tactile.set_maps(self.pads.frames(cts, t_s))
        self.renders += 1

    def _on_step(self, plant, _h_s: float) -> None:
        now = plant.now_ns
        if now < self._next_ns:
            return
        self._next_ns = now + self.refresh_ns
        # While the contacts stay as they were (nothing touching, or a steady hold), a new
        # noise draw every rest_refresh_s is enough; any change is rendered at once.
        contacts = self.contacts()
        if not _same(contacts, self._last) or now >= self._rest_due_ns:
            self.render(contacts)
            self._last = contacts
            self._rest_due_ns = now + self.rest_refresh_ns


#: Contacts closer than this count as unchanged (force fraction, centre mm).
STEADY_FORCE_FRAC = 0.002
STEADY_MOVE_MM = 0.02


def _same(a: tuple, b: tuple | None) -> bool:
    if b is None:
        return False
    for x, y in zip(a, b, strict=True):
        if (x is None) != (y is None):
            return False
        if x is None:
            continue
        if abs(x.force_N - y.force_N) > STEADY_FORCE_FRAC * max(x.force_N, y.force_N):
            return False
        if abs(x.row_mm - y.row_mm) > STEADY_MOVE_MM or abs(x.col_mm - y.col_mm) > STEADY_MOVE_MM:
            return False
        if x.tilt != y.tilt or x.shape != y.shape:
            return False
    return True
