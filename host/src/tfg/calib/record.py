# SPDX-License-Identifier: Apache-2.0
"""`calib/<unit>.json` (schema "tfg-calib/1"): write, load, check, to/from the firmware record.

The "table" is what the firmware stores (``force_calib_t``); "points" are the
raw steps with fit and flags, for people. ``check_table`` applies the
firmware's own rules (firmware/core/force/force_calib.c) so a file the device
would refuse is refused here first, with the reason.
"""

from __future__ import annotations

import json
import math
import zlib
from pathlib import Path

from tfg.link import messages
from tfg.link.calib_table import CalibTable

SCHEMA = "tfg-calib/1"
MAX_POINTS = 32
PWM_FULL_SCALE = messages.PWM_FULL_SCALE
PWM_ABS_MAX = messages.PWM_ABS_MAX
HARD_CEILING_N = messages.HARD_CEILING_mN / 1000
FLOOR_MAX_N = 2.0
SLOPE_MIN_N = messages.CALIB_SLOPE_MIN_mN_per_count / 1000  # N per PWM count
SLOPE_MAX_N = messages.CALIB_SLOPE_MAX_mN_per_count / 1000
TEMP_MIN_C, TEMP_MAX_C = -20.0, 80.0


class CalibrationError(ValueError):
    """A calibration file that must not be used; the message says why, in one line."""


def unit_id_for(unit: str) -> int:
    """The firmware's 32-bit unit id for a unit name (CRC-32 of it; never 0, the generic id)."""
    return zlib.crc32(unit.encode("utf-8")) or 1


def _pwm_for(table: list[tuple[int, float]], running: int, force_N: float) -> float:
    (p0, f0) = table[0]
    if force_N <= f0:
        return running + (p0 - running) * force_N / f0
    for (pa, fa), (pb, fb) in zip(table, table[1:], strict=False):
        if force_N <= fb:
            return pa + (pb - pa) * (force_N - fa) / (fb - fa)
    return table[-1][0]


def check_table(table: list[tuple[int, float]], breakaway: int, running: int,
                temp_C: float) -> str | None:
    """What the firmware would refuse in this map, as "kind: detail", or None if fine."""
    if not MAX_POINTS >= len(table) >= 2:
        return f"out of range: {len(table)} table points (2..{MAX_POINTS})"
    if not TEMP_MIN_C <= temp_C <= TEMP_MAX_C:
        return f"out of range: temp_C {temp_C} outside {TEMP_MIN_C}..{TEMP_MAX_C}"
    if not 0 <= running <= breakaway <= PWM_ABS_MAX:
        return f"out of range: friction running {running} / breakaway {breakaway} counts"
    for (pa, fa), (pb, fb) in zip(table, table[1:], strict=False):
        if pb <= pa or fb <= fa:
            return f"not monotone: force {fb} N at PWM {pb} after {fa} N at PWM {pa}"
    p0, f0 = table[0]
    if p0 < running or not 0 < f0 <= FLOOR_MAX_N:
        return f"out of range: first point {f0} N at PWM {p0} (0..{FLOOR_MAX_N} N, >= running)"
    for (pa, fa), (pb, fb) in zip(table, table[1:], strict=False):
        slope = (fb - fa) / (pb - pa)
        if pb > PWM_FULL_SCALE or not SLOPE_MIN_N <= slope <= SLOPE_MAX_N:
            return (f"out of range: slope {slope:.3f} N/count between PWM {pa} and {pb} "
                    f"({SLOPE_MIN_N}..{SLOPE_MAX_N})")
    top = min(table[-1][1], HARD_CEILING_N)
    if _pwm_for(table, running, top) > PWM_ABS_MAX:
        return f"out of range: {top} N needs more than {PWM_ABS_MAX} counts"
    return None


def to_calib_table(doc: dict):
    """The CalibTable (the firmware record's layout) of a calibration document."""
    fr, geo = doc["friction"], doc["geometry"]
    return CalibTable(
        [(int(p["pwm_counts"]), int(round(p["force_N"] * 1000))) for p in doc["table"]],
        int(fr["pwm_breakaway_counts"]), int(fr["pwm_running_counts"]),
        ref_temp_dC=int(round(doc["temp_C"] * 10)), unit_id=int(doc["unit_id"]),
        calib_id=int(doc["calib_id"]), pos_open_counts=tuple(geo["pos_open_counts"]),
        travel_um_per_rev=int(geo["travel_um_per_rev"]), width_open_um=int(geo["width_open_um"]))


def doc_from_table(table, unit: str, **extra) -> dict:
    """A calibration document around a CalibTable (points in mN there, N here)."""
    doc = {
        "schema": SCHEMA,
        "unit": unit,
        "unit_id": table.unit_id,
        "calib_id": table.calib_id,
        "temp_C": table.ref_temp_dC / 10.0,
        "friction": {"pwm_breakaway_counts": table.pwm_breakaway,
                     "pwm_running_counts": table.pwm_running},
        "geometry": {"pos_open_counts": list(table.pos_open_counts),
                     "travel_um_per_rev": table.travel_um_per_rev,
                     "width_open_um": table.width_open_um},
        "table": [{"pwm_counts": p, "force_N": f / 1000.0} for p, f in table.points],
    }
    doc.update(extra)
    return doc


def save_calibration(doc: dict, path: str | Path) -> Path:
    """Write doc as a calibration file, whole or not at all (an old file stays intact)."""
    from tfg.fileio import write_atomic

    return write_atomic(path, json.dumps(doc, indent=1) + "\n")


def _whole(value, lo: int, hi: int, what: str) -> int:
    """value if it is a whole number (an int in JSON, not 12.0, "12" or true) in lo..hi."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise CalibrationError(f"malformed: {what} must be a whole number, got {value!r}")
    if not lo <= value <= hi:
        raise CalibrationError(f"out of range: {what} {value} outside {lo}..{hi}")
    return value


def _check_fields(doc: dict) -> None:
    """The fields every reader relies on: types and ranges, one rule a line."""
    name = doc.get("unit")
    if not isinstance(name, str) or not name:
        raise CalibrationError(f"malformed: unit must be the unit's name, got {name!r}")
    uid = _whole(doc.get("unit_id"), 0, 0xFFFFFFFF, "unit_id")
    # 0: a generic table; else the unit's name hashes to it, or names it (`calib pull`
    # writes unit-<id in hex> when it is not told the name).
    if uid not in (0, unit_id_for(name)) and name != f"unit-{uid:08x}":
        raise CalibrationError(f"other unit: unit_id {uid} is not unit {name!r}'s "
                               f"({unit_id_for(name)}; 0 for a generic table)")
    _whole(doc.get("calib_id"), 0, 0xFFFFFFFF, "calib_id")
    table = doc.get("table")
    if not isinstance(table, list) or not all(isinstance(p, dict) for p in table):
        raise CalibrationError("malformed: table must be a list of {pwm_counts, force_N}")
    for p in table:
        _whole(p.get("pwm_counts"), 0, PWM_FULL_SCALE, "table pwm_counts")
        f = p.get("force_N")
        if isinstance(f, bool) or not isinstance(f, (int, float)):
            raise CalibrationError(f"malformed: table force_N must be a number, got {f!r}")
    fr, geo = doc.get("friction"), doc.get("geometry")
    if not isinstance(fr, dict) or not isinstance(geo, dict):
        raise CalibrationError("malformed: friction and geometry must be objects")
    _whole(fr.get("pwm_breakaway_counts"), 0, PWM_ABS_MAX, "pwm_breakaway_counts")
    _whole(fr.get("pwm_running_counts"), 0, PWM_ABS_MAX, "pwm_running_counts")
    pos = geo.get("pos_open_counts")
    if not isinstance(pos, list) or len(pos) != 2:
        raise CalibrationError(f"malformed: pos_open_counts must be two counts, got {pos!r}")
    for c in pos:
        _whole(c, 0, 4095, "pos_open_counts")
    _whole(geo.get("travel_um_per_rev"), 10_000, 200_000, "travel_um_per_rev")
    _whole(geo.get("width_open_um"), 10_000, 200_000, "width_open_um")
    fit = doc.get("fit")
    if fit is not None and not (isinstance(fit, dict) and isinstance(fit.get("residual_rms_N"),
                                                                      (int, float))):
        raise CalibrationError("malformed: fit must be an object with residual_rms_N")
    points = doc.get("points")
    if points is not None and not (isinstance(points, list) and all(
            isinstance(p, dict) and isinstance(p.get("flags", []), list) for p in points)):
        raise CalibrationError("malformed: points must be a list of measured points")


def validate(doc: dict, unit: str | None = None) -> None:
    """Raise CalibrationError (one line: which rule, what was found) unless doc is usable:
    the one check `calib show`, `calib push` and every other reader rely on."""
    if not isinstance(doc, dict) or doc.get("schema") != SCHEMA:
        got = doc.get("schema") if isinstance(doc, dict) else type(doc).__name__
        raise CalibrationError(f"other schema: {got!r}, this tfg reads {SCHEMA!r}")
    if unit is not None and doc.get("unit") != unit:
        raise CalibrationError(f"other unit: file is for {doc.get('unit')!r}, not {unit!r}")
    _check_fields(doc)
    try:
        table = [(int(p["pwm_counts"]), float(p["force_N"])) for p in doc["table"]]
        fr = doc["friction"]
        breakaway, running = int(fr["pwm_breakaway_counts"]), int(fr["pwm_running_counts"])
        temp_C = float(doc["temp_C"])
        to_calib_table(doc)
    except (KeyError, TypeError, ValueError) as exc:
        raise CalibrationError(f"malformed: missing or bad field {exc}") from None
    if not all(math.isfinite(f) for _, f in table):
        raise CalibrationError("out of range: a table force is not a finite number")
    why = check_table(table, breakaway, running, temp_C)
    if why is not None:
        raise CalibrationError(why)


def load_calibration(path: str | Path, unit: str | None = None) -> dict:
    """Read and check a calibration file; unit: refuse a file for any other unit."""
    path = Path(path)
    from tfg.fileio import MAX_CALIB_READ_B, read_text_bounded

    try:
        text = read_text_bounded(path, MAX_CALIB_READ_B)  # ValueError (too big, not text): one line
    except ValueError as exc:
        raise CalibrationError(str(exc)) from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CalibrationError(f"{path}: not JSON ({exc.msg} at line {exc.lineno})") from None
    try:
        validate(doc, unit)
    except CalibrationError as exc:
        raise CalibrationError(f"{path}: {exc}") from None
    return doc
