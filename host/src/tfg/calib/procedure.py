# SPDX-License-Identifier: Apache-2.0
"""`tfg calib force` on the simulated gripper: steps, fit, record, push, read back.

The drive, approach, friction ramp and stepping are the rig's quick routine
(``hil_sim.scenarios.grip_rig.PlantRig.measure_calibration``); this module
supplies the reference readings (the simulated load cell through its HX711
board, or a person typing), fits the monotone map and writes the record.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

from tfg._sim import require_hil_sim
from tfg.calib.fit import Fit, fit_points
from tfg.calib.gauges import LineGauge
from tfg.calib.record import SCHEMA, check_table, doc_from_table, unit_id_for
from tfg.link.calib_table import CalibTable

log = logging.getLogger(__name__)

#: Default PWM steps (counts): the rig's list, dense where friction bends the map.
DEFAULT_PWMS: tuple[int, ...] = (7, 8, 9, 10, 12, 15, 20, 30, 45, 65, 90, 120, 150, 180, 210,
                                 225)
#: Least hold of each step before the gauge is read (ms of simulated time).
HOLD_MS = 200


@dataclass
class Result:
    """A finished calibration: the document, the fit, device verdict, simulated time (s)."""

    doc: dict
    fit: Fit
    put_rc: int
    readback_ok: bool
    sim_duration_s: float


def sim_gauge_for(rig, seed: int = 1, unit: str = "N", cell_params=None):
    """A simulated 5 kg load cell + HX711 board on rig's plant: (cell, board, the board
    read as a line stream); cell_params: its LoadCellParams (default the nominal cell)."""
    plant = require_hil_sim("hil_sim.plant")
    cell = plant.LoadCell(cell_params, rng=seed)
    cell.attach(rig.plant)
    board = plant.HX711Board(cell, tare_samples=5, unit=unit)
    gauge = LineGauge(board.read, lambda s: rig.run_ms(s * 1000.0), unit=unit)
    return cell, board, gauge


class BoardOnPty:
    """The simulated HX711 board's lines served on a pseudo-terminal as a board's USB
    serial port would carry them; ``pump()`` sends what it printed since the last call.
    Like a real port's driver buffer, it keeps at most ``keep_bytes`` of unread lines
    (whole lines, the newest) when the reader has not been polling."""

    def __init__(self, board, keep_bytes: int = 2048) -> None:
        import os
        import tty

        self.board = board
        self.keep_bytes = keep_bytes
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self.slave)

    def pump(self) -> None:
        import os

        data = self.board.read()
        if len(data) > self.keep_bytes:
            cut = data.find(b"\n", len(data) - self.keep_bytes)
            data = data[cut + 1:] if cut >= 0 else b""
        try:
            os.write(self.master, data)
        except BlockingIOError:
            pass  # the reader is not draining the port: the bytes are lost, as on a UART

    def close(self) -> None:
        import os

        os.close(self.master)
        os.close(self.slave)


def check_steps(pwms: tuple[int, ...]) -> None:
    """ValueError (one line) unless every PWM step is one the firmware drives as asked: at
    most its 45 N PWM (the clamp of every mode, the calibration drive included)."""
    from tfg.link.messages import PWM_45N_NOMINAL

    over = [p for p in pwms if p > PWM_45N_NOMINAL]
    if over:
        raise ValueError(f"PWM step(s) {', '.join(map(str, over))} above the firmware's 45 N "
                         f"PWM ({PWM_45N_NOMINAL} counts), which clamps them: use steps up to "
                         f"{PWM_45N_NOMINAL}")


def _note_left_out(fw, pwms: tuple[int, ...]) -> None:
    """Say (-v) which steps the rig will leave out under the stored table's clamp."""
    from tfg.calib.clamp import clamp_counts, drivable_steps, left_out_note

    active = CalibTable.decode(fw.calib_get())
    clamp = clamp_counts(active.calib_id, active.points)
    dropped = drivable_steps(tuple(pwms), clamp)[1]
    if dropped:
        log.info(left_out_note(dropped, clamp))  # a campaign calibrates many: not a warning


def run_sim(unit: str, pwms: tuple[int, ...] = DEFAULT_PWMS, gauge: str = "sim",
            manual=None, seed: int = 1, gauge_unit: str = "N", plant=None) -> Result:
    """The whole procedure on a fresh simulated gripper. gauge: "sim" (the simulated
    HX711 board's lines read directly), "serial" (the same board on a pseudo-terminal,
    read through SerialGauge exactly as a real board on a serial port) or "manual"
    (manual: a ManualGauge asked at each step). gauge_unit: what the simulated board
    prints, "N" or "g" (grams-force), read back in the same unit. plant: a sampled unit
    (``hil_sim.plant.units.Unit``: its params, servo_base and load_cell), default the
    reference build with a nominal load cell."""
    check_steps(pwms)
    PlantRig = require_hil_sim("hil_sim.scenarios.grip_rig").PlantRig
    if gauge not in ("sim", "serial", "manual"):
        raise ValueError(f"gauge {gauge!r} is not sim, serial or manual")
    # The load cell is the reference: the pads' tactile scan is not needed.
    rig = (PlantRig(jaw_width_m=0.026, tactile=False) if plant is None else
           PlantRig(jaw_width_m=0.026, tactile=False, params=plant.params,
                    servo_base=plant.servo_base))
    rig.start()
    _note_left_out(rig.fw, pwms)
    t0_ns = rig.now_ns
    cell, board, line_gauge = sim_gauge_for(rig, seed, gauge_unit,
                                            None if plant is None else plant.load_cell)
    pty = None
    reader = {"sim": line_gauge, "manual": manual}.get(gauge)
    if gauge == "serial":
        import time as _time

        from tfg.calib.gauges import SerialGauge

        pty = BoardOnPty(board)

        def wait(s: float) -> None:
            rig.run_ms(s * 1000.0)
            pty.pump()
            _time.sleep(0.001)  # let the bytes cross the pty

        reader = SerialGauge(pty.path, wait=wait, unit=gauge_unit)
    if reader is None:
        raise ValueError(f"gauge {gauge!r} needs a reader")
    try:
        return _procedure(rig, t0_ns, unit, pwms, gauge, cell, line_gauge, reader)
    finally:
        if pty is not None:
            reader.close()
            pty.close()


def _procedure(rig, t0_ns: int, unit: str, pwms: tuple[int, ...], gauge: str, cell,
               line_gauge, reader) -> Result:
    # Let the board tare on the empty jaw before any step.
    rig.run_ms(800)
    line_gauge.readings()
    raw: list[tuple[int, float]] = []

    def read_force_N(pwm: int, hold_ms: int) -> float:
        rig.run_ms(hold_ms)
        force = reader.read(pwm)
        raw.append((pwm, force))
        return force

    try:
        measured = rig.measure_calibration(pwms=tuple(pwms), gauge=cell.block,
                                           hold_ms=HOLD_MS, read_force_N=read_force_N)
    except (ZeroDivisionError, IndexError, StopIteration):
        # The rig's friction estimate needs two rising positive readings.
        raise ValueError(f"readings {raw} have no two rising positive steps to fit") from None
    sim_s = (rig.now_ns - t0_ns) / 1e9
    # The jaw geometry is not measured: kept from the active record, as over the link
    # (a unit's pulley and horn spread shows in its widths, not in its force map).
    active = CalibTable.decode(rig.fw.calib_get())
    measured.pos_open_counts = active.pos_open_counts
    measured.travel_um_per_rev = active.travel_um_per_rev
    measured.width_open_um = active.width_open_um
    fit = fit_points(raw)
    running = fit.pwm_running_counts
    breakaway = max(measured.pwm_breakaway, running)
    measured.points = [(p, int(round(f * 1000))) for p, f in fit.table]
    measured.pwm_running = running
    measured.pwm_breakaway = breakaway
    measured.unit_id = unit_id_for(unit)
    measured.calib_id = int(time.time())
    doc = document(unit, measured, fit, source=f"sim/{gauge}", sim_s=sim_s)
    why = check_table([(p, f / 1000) for p, f in measured.points], breakaway, running,
                      measured.ref_temp_dC / 10)
    if why is not None:
        raise RuntimeError(f"the fit is not a usable map ({why})")
    put_rc, readback_ok = push(rig.fw, measured)
    return Result(doc, fit, put_rc, readback_ok, sim_s)


def push(fw, table) -> tuple[int, bool]:
    """Store table in the device and read it back: (device rc, readback equal)."""
    rc = fw.calib_put(table.encode())
    back = CalibTable.decode(fw.calib_get())
    same = (back.points == table.points and back.unit_id == table.unit_id
            and back.calib_id == table.calib_id and back.pwm_running == table.pwm_running)
    return rc, same


def document(unit: str, table, fit: Fit, *, source: str, sim_s: float | None) -> dict:
    """The `calib/<unit>.json` document of one run."""
    points = [{"pwm_counts": p.pwm_counts, "force_N": round(p.force_N, 4),
               "fit_force_N": None if p.fit_force_N is None else round(p.fit_force_N, 4),
               "residual_N": None if p.residual_N is None else round(p.residual_N, 4),
               "used": p.used, "flags": list(p.flags)} for p in fit.points]
    extra = {
        "source": source,
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "fit": {"method": "isotonic (pool adjacent violators), ties merged",
                "residual_rms_N": round(fit.residual_rms_N, 4),
                "n_used": sum(p.used for p in fit.points), "n_steps": len(fit.points)},
        "points": points,
    }
    if sim_s is not None:
        extra["procedure"] = {"sim_duration_s": round(sim_s, 3), "hold_ms": HOLD_MS}
    doc = doc_from_table(table, unit, **extra)
    assert doc["schema"] == SCHEMA
    return doc


def default_reference_doc() -> dict:
    """The reference build's default calibration, straight from the firmware's table."""
    fw = require_hil_sim("hil_sim.grip_lockstep").GripFirmware()
    table = CalibTable.decode(fw.calib_default())
    return doc_from_table(table, "default_reference", source="firmware default table",
                          assumptions=DEFAULT_ASSUMPTIONS)


#: Assumptions behind the firmware's default table (firmware/core/force/force_calib_default.c).
DEFAULT_ASSUMPTIONS = [
    "XL430-W250-T stall torque 1.5 N*m at 12 V (datasheet) at 100 % PWM (885 counts); "
    "stall torque proportional to PWM",
    "pulley pitch radius 8.5 mm: 176.5 N at 100 % PWM, 199.4 mN per count",
    "belt and rail pass the torque on without loss at stall; force equal along the finger",
    "friction is the 0.45 N force floor: 2 counts while moving (running), 4 counts to "
    "break away",
    "copper at 25 degC during the calibration",
    "jaw fully open (95 mm) at Present Position 200 on both servos; 53.407 mm travel per turn",
    "unit_id 0: generic, not measured on any unit",
]
