# SPDX-License-Identifier: Apache-2.0
"""Load and check the host-link schema (firmware/link/tfg_link.schema.toml) and tfg_err.h.

Produces a `Schema` with every payload laid out (offsets, fixed and maximum lengths) and the
schema hash: the first 4 bytes of the SHA-256 of the canonical JSON of everything that changes
the bytes on the wire or their meaning (IDs, names, types, counts, ranges, units, scales, enum
and error values, framing constants), but not the doc strings. Python 3.11 standard library.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import tomllib

# Changing the frame layout in link_frame.c / framing.py must change this text (and the hash).
FRAMING = ("COBS, 0x00 delimiter; header u8 version, u8 msg_id, u8 flags, u16 seq, u32 t_us; "
           "payload; CRC-32 IEEE (reflected 0xEDB88320, init/xorout 0xFFFFFFFF) LE over "
           "header+payload; flag bit0 SYNC")

TYPES = {  # name: (bytes, C type, struct format char, lowest, highest)
    "u8": (1, "uint8_t", "B", 0, 0xFF),
    "i8": (1, "int8_t", "b", -0x80, 0x7F),
    "u16": (2, "uint16_t", "H", 0, 0xFFFF),
    "i16": (2, "int16_t", "h", -0x8000, 0x7FFF),
    "u32": (4, "uint32_t", "I", 0, 0xFFFFFFFF),
    "i32": (4, "int32_t", "i", -0x80000000, 0x7FFFFFFF),
    "f32": (4, "float", "f", None, None),
    "bool": (1, "bool", "B", 0, 1),
}

# Physical units and the suffix a field name carrying them must end with.
UNIT_SUFFIX = {"mN": "_mN", "mN/count": "_mN_per_count", "mN/mm": "_mN_per_mm",
               "mN/(mm/s)": "_mN_per_mm_s", "um": "_um", "mm/s": "_mm_s",
               "um/s": "_um_s", "dC": "_dC", "us": "_us", "ms": "_ms", "permille": "_permille",
               "bytes": "", "count": "", "taxel": "", "": ""}

CLASSES = {  # class: (first ID, last ID, direction)
    "command": (0x01, 0x3F, "to_device"),
    "reply": (0x40, 0x5F, "to_host"),
    "event": (0x60, 0x7F, "to_host"),
    "telemetry": (0x80, 0xBF, "to_host"),
}

ERR_ENUM = "err"  # built-in enum name for tfg_err_t fields

_SNAKE = re.compile(r"[a-z][a-z0-9]*(_[a-zA-Z0-9]+)*")
_UPPER = re.compile(r"[A-Z][A-Z0-9]*(_[A-Z0-9]+)*")


class SchemaError(Exception):
    """The schema or tfg_err.h is malformed; the message says where and what."""


@dataclass(frozen=True)
class EnumValue:
    name: str
    value: int
    doc: str


@dataclass(frozen=True)
class Limit:
    name: str                 # snake_case ending in its unit suffix: hard_ceiling_mN
    value: int
    unit: str
    doc: str

    @property
    def const(self) -> str:
        """Constant name: upper case, the unit suffix kept as written (HARD_CEILING_mN)."""
        suffix = UNIT_SUFFIX[self.unit]
        base = self.name.removesuffix(suffix) if suffix else self.name
        return base.upper() + suffix


@dataclass(frozen=True)
class Enum:
    name: str
    type: str
    doc: str
    values: tuple[EnumValue, ...]
    is_flags: bool = False


@dataclass(frozen=True)
class Field:
    name: str
    type: str
    doc: str
    unit: str = ""
    count: int = 1            # elements of a fixed array (1 = scalar)
    max_count: int = 0        # > 0: variable tail array of at most this many elements
    min: int | float | None = None
    max: int | float | None = None
    enum: str | None = None
    flags: str | None = None
    scale: float | None = None
    offset: int = 0           # byte offset in the payload

    @property
    def size(self) -> int:
        return TYPES[self.type][0]

    @property
    def is_tail(self) -> bool:
        return self.max_count > 0


@dataclass(frozen=True)
class Message:
    name: str
    id: int
    cls: str
    doc: str
    fields: tuple[Field, ...]
    reply: str | None
    extensible: bool
    fixed_len: int            # bytes before the tail (or all of them)
    max_len: int              # largest accepted payload (bytes)

    @property
    def direction(self) -> str:
        return CLASSES[self.cls][2]

    @property
    def tail(self) -> Field | None:
        return self.fields[-1] if self.fields and self.fields[-1].is_tail else None


@dataclass(frozen=True)
class ErrCode:
    name: str                 # C name, e.g. TFG_ERR_LINK_CRC
    value: int
    doc: str
    group: str

    @property
    def short(self) -> str:
        """Name without the TFG_ / TFG_ERR_ prefix: OK, LINK_CRC."""
        return self.name.removeprefix("TFG_ERR_").removeprefix("TFG_")


@dataclass
class Schema:
    version: int
    max_payload: int
    chunk_bytes: int
    doc: str
    enums: dict[str, Enum]
    limits: dict[str, Limit]
    framing: dict[str, Limit]
    errors: list[ErrCode]
    messages: list[Message]
    err_source: str
    sha256: str = ""
    hash32: int = 0
    canonical: str = field(default="", repr=False)

    def message(self, name: str) -> Message:
        return next(m for m in self.messages if m.name == name)


def _need(d: dict, key: str, where: str, typ: type | tuple[type, ...]):
    if key not in d:
        raise SchemaError(f"{where}: missing '{key}'")
    if not isinstance(d[key], typ) or isinstance(d[key], bool) and typ is not bool:
        raise SchemaError(f"{where}: '{key}' has the wrong type")
    return d[key]


def _doc(d: dict, where: str) -> str:
    text = _need(d, "doc", where, str).strip()
    if not text or "*/" in text or '"""' in text or "\\" in text:
        raise SchemaError(f"{where}: doc must be non-empty, without */, triple quotes or \\")
    return " ".join(text.split())


def _only(d: dict, allowed: set[str], where: str) -> None:
    extra = sorted(set(d) - allowed)
    if extra:
        raise SchemaError(f"{where}: unknown key(s) {', '.join(extra)}")


def _load_enum(name: str, raw: dict, is_flags: bool) -> Enum:
    where = f"{'flags' if is_flags else 'enums'}.{name}"
    _only(raw, {"type", "doc", "bits" if is_flags else "values"}, where)
    if not _SNAKE.fullmatch(name) or name == ERR_ENUM:
        raise SchemaError(f"{where}: name must be snake_case and not '{ERR_ENUM}'")
    typ = _need(raw, "type", where, str)
    if typ not in ("u8", "u16", "u32"):
        raise SchemaError(f"{where}: type must be u8, u16 or u32")
    key = "bits" if is_flags else "values"
    items = _need(raw, key, where, list)
    values, names, nums = [], set(), set()
    for k, item in enumerate(items):
        w = f"{where}.{key}[{k}]"
        _only(item, {"name", "doc", "bit" if is_flags else "value"}, w)
        vname = _need(item, "name", w, str)
        num = _need(item, "bit" if is_flags else "value", w, int)
        limit = TYPES[typ][0] * 8 if is_flags else TYPES[typ][4] + 1
        if not _UPPER.fullmatch(vname) or vname in names or num in nums or not 0 <= num < limit:
            raise SchemaError(f"{w}: need a new UPPER_CASE name and a new value in range")
        names.add(vname)
        nums.add(num)
        values.append(EnumValue(vname, num, _doc(item, w)))
    if not values:
        raise SchemaError(f"{where}: no {key}")
    return Enum(name, typ, _doc(raw, where), tuple(values), is_flags)


def _bound(raw: dict, key: str, typ: str, w: str,
           limits: dict[str, Limit]) -> int | float | None:
    if key not in raw:
        return None
    v = raw[key]
    if isinstance(v, str):  # a limit by name ("-name": its negative): the number has one home
        sign, ref = (-1, v[1:]) if v.startswith("-") else (1, v)
        if ref not in limits:
            raise SchemaError(f"{w}: {key} = '{v}' names no entry of [limits]")
        if limits[ref].unit != raw.get("unit", ""):
            raise SchemaError(f"{w}: {key} = '{v}' is in {limits[ref].unit or 'no unit'}, "
                              f"the field in {raw.get('unit', '') or 'no unit'}")
        v = sign * limits[ref].value
    if typ == "f32":
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise SchemaError(f"{w}: {key} must be a number")
        return float(v)
    if not isinstance(v, int) or isinstance(v, bool):
        raise SchemaError(f"{w}: {key} must be an integer")
    lo, hi = TYPES[typ][3], TYPES[typ][4]
    if not lo <= v <= hi:
        raise SchemaError(f"{w}: {key} = {v} outside the {typ} range {lo}..{hi}")
    return v


def _load_field(raw: dict, w: str, enums: dict[str, Enum],
                limits: dict[str, Limit]) -> Field:
    _only(raw, {"name", "type", "doc", "unit", "count", "max_count", "min", "max", "enum",
                "flags", "scale"}, w)
    name = _need(raw, "name", w, str)
    typ = _need(raw, "type", w, str)
    if not _SNAKE.fullmatch(name):
        raise SchemaError(f"{w}: field name '{name}' must be snake_case (units may be mixed case)")
    if typ not in TYPES:
        raise SchemaError(f"{w}: type must be one of {', '.join(TYPES)}")
    unit = raw.get("unit", "")
    if unit not in UNIT_SUFFIX:
        known = ", ".join(u for u in UNIT_SUFFIX if u)
        raise SchemaError(f"{w}: unknown unit '{unit}' (known: {known})")
    if not name.endswith(UNIT_SUFFIX[unit]):
        raise SchemaError(f"{w}: a field in {unit} must be named *{UNIT_SUFFIX[unit]}")
    count = raw.get("count", 1)
    max_count = raw.get("max_count", 0)
    if not isinstance(count, int) or not isinstance(max_count, int) or count < 1 or max_count < 0:
        raise SchemaError(f"{w}: count must be >= 1 and max_count >= 0")
    if count > 1 and max_count:
        raise SchemaError(f"{w}: count and max_count exclude each other")
    enum, flags = raw.get("enum"), raw.get("flags")
    if enum is not None and flags is not None:
        raise SchemaError(f"{w}: enum and flags exclude each other")
    for ref, is_flags in ((enum, False), (flags, True)):
        if ref is None:
            continue
        if ref == ERR_ENUM and not is_flags:
            if typ != "u16":
                raise SchemaError(f"{w}: error-code fields must be u16")
            continue
        e = enums.get(ref)
        if e is None or e.is_flags != is_flags:
            raise SchemaError(f"{w}: no {'flags' if is_flags else 'enum'} named '{ref}'")
        if e.type != typ:
            raise SchemaError(f"{w}: type {typ} differs from {ref}'s type {e.type}")
    scale = raw.get("scale")
    if scale is not None and (not isinstance(scale, (int, float)) or scale <= 0):
        raise SchemaError(f"{w}: scale must be a positive number")
    lo, hi = _bound(raw, "min", typ, w, limits), _bound(raw, "max", typ, w, limits)
    if (enum or flags or typ == "bool") and (lo is not None or hi is not None):
        raise SchemaError(f"{w}: enum, flags and bool fields take no min/max")
    if lo is not None and hi is not None and lo > hi:
        raise SchemaError(f"{w}: min > max")
    return Field(name, typ, _doc(raw, w), unit, count, max_count, lo, hi, enum, flags,
                 None if scale is None else float(scale))


def _load_message(raw: dict, k: int, enums: dict[str, Enum], max_payload: int,
                  chunk_bytes: int, limits: dict[str, Limit]) -> Message:
    where = f"message[{k}]"
    _only(raw, {"name", "id", "class", "doc", "fields", "reply", "extensible"}, where)
    name = _need(raw, "name", where, str)
    where = f"message '{name}'"
    if not _SNAKE.fullmatch(name) or any(c.isupper() for c in name):
        raise SchemaError(f"{where}: name must be lower snake_case")
    cls = _need(raw, "class", where, str)
    if cls not in CLASSES:
        raise SchemaError(f"{where}: class must be one of {', '.join(CLASSES)}")
    msg_id = _need(raw, "id", where, int)
    first, last, _ = CLASSES[cls]
    if not first <= msg_id <= last:
        raise SchemaError(f"{where}: a {cls} ID must be in 0x{first:02X}..0x{last:02X}")
    extensible = raw.get("extensible", False)
    reply = raw.get("reply", "ack" if cls == "command" else None)
    if cls != "command" and "reply" in raw:
        raise SchemaError(f"{where}: only commands have a reply")
    raw_fields = _need(raw, "fields", where, list)
    if not raw_fields:
        raise SchemaError(f"{where}: needs at least one field")
    fields, names, offset = [], set(), 0
    for j, rf in enumerate(raw_fields):
        f = _load_field(rf, f"{where}.fields[{j}]", enums, limits)
        if f.name in names:
            raise SchemaError(f"{where}: duplicate field {f.name}")
        names.add(f.name)
        if f.is_tail and j != len(raw_fields) - 1:
            raise SchemaError(f"{where}: only the last field may have max_count")
        if f.is_tail and (extensible or f.max_count * f.size > chunk_bytes):
            raise SchemaError(f"{where}: a tail array needs a non-extensible message and at "
                              f"most {chunk_bytes} bytes")
        fields.append(Field(**{**f.__dict__, "offset": offset}))
        offset += f.size * (f.count if not f.is_tail else 0)
    tail = fields[-1] if fields[-1].is_tail else None
    if tail is not None and f"n_{tail.name}" in names:
        raise SchemaError(f"{where}: n_{tail.name} is taken by the length of {tail.name}")
    longest = offset + (tail.size * tail.max_count if tail else 0)
    if longest > max_payload:
        raise SchemaError(f"{where}: {longest} payload bytes exceed max_payload {max_payload}")
    return Message(name, msg_id, cls, _doc(raw, where), tuple(fields), reply, extensible, offset,
                   max_payload if extensible else longest)


_ERR_LINE = re.compile(r"\s*(TFG_[A-Z0-9_]+)\s*=\s*(\d+)\s*,\s*(?:///<\s*(.*?))?\s*")
_ERR_GROUP = re.compile(r"\s*/\*\s*(.*?)\s*\*/\s*")


def load_errors(path: Path) -> list[ErrCode]:
    """Every code of the tfg_err_t enum, with its doc and group comment, in file order."""
    text = path.read_text(encoding="utf-8")
    m = re.search(r"typedef enum \{(.*?)\} tfg_err_t;", text, re.S)
    if not m:
        raise SchemaError(f"{path.name}: no 'typedef enum {{ ... }} tfg_err_t;'")
    codes, group = [], ""
    by_value: dict[int, str] = {}
    for line in m.group(1).splitlines():
        if not line.strip():
            continue
        g = _ERR_GROUP.fullmatch(line)
        if g:
            group = g.group(1)
            continue
        e = _ERR_LINE.fullmatch(line)
        if not e:
            raise SchemaError(f"{path.name}: cannot read enum line '{line.strip()}'")
        name, value, doc = e.group(1), int(e.group(2)), (e.group(3) or "").strip()
        if value in by_value:
            raise SchemaError(f"{path.name}: {name} and {by_value[value]} share the value {value}; "
                              "error numbers must be unique (append a new one instead)")
        if value > 0xFFFF:
            raise SchemaError(f"{path.name}: {name} = {value} does not fit the u16 on the wire")
        by_value[value] = name
        codes.append(ErrCode(name, value, doc or name, group))
    if not codes or codes[0].name != "TFG_OK" or codes[0].value != 0:
        raise SchemaError(f"{path.name}: the first code must be TFG_OK = 0")
    return codes


def _load_limits(raw: dict, section: str = "limits") -> dict[str, Limit]:
    limits: dict[str, Limit] = {}
    for name, body in raw.items():
        w = f"{section}.{name}"
        if not isinstance(body, dict):
            raise SchemaError(f"{w}: must be a table {{ value, unit, doc }}")
        _only(body, {"value", "unit", "doc"}, w)
        value = _need(body, "value", w, int)
        unit = body.get("unit", "")
        if unit not in UNIT_SUFFIX:
            raise SchemaError(f"{w}: unknown unit '{unit}'")
        if not _SNAKE.fullmatch(name) or not name.endswith(UNIT_SUFFIX[unit]):
            raise SchemaError(f"{w}: a limit is snake_case and ends in its unit "
                              f"({UNIT_SUFFIX[unit] or 'no suffix'})")
        limits[name] = Limit(name, value, unit, _doc(body, w))
    return limits


def _canonical(s: Schema) -> str:
    def enum_c(e: Enum) -> dict:
        return {"type": e.type, "flags": e.is_flags,
                "values": [[v.name, v.value] for v in e.values]}

    def field_c(f: Field) -> dict:
        return {"name": f.name, "type": f.type, "unit": f.unit, "count": f.count,
                "max_count": f.max_count, "min": f.min, "max": f.max, "enum": f.enum,
                "flags": f.flags, "scale": f.scale}

    body = {
        "framing": FRAMING,
        "protocol": {"version": s.version, "max_payload": s.max_payload,
                     "chunk_bytes": s.chunk_bytes},
        "enums": {n: enum_c(e) for n, e in sorted(s.enums.items())},
        "limits": {n: [lim.value, lim.unit] for n, lim in sorted(s.limits.items())},
        "framing_constants": {n: c.value for n, c in sorted(s.framing.items())},
        "errors": [[e.name, e.value] for e in s.errors],
        "messages": [{"id": m.id, "name": m.name, "class": m.cls, "reply": m.reply,
                      "extensible": m.extensible, "fields": [field_c(f) for f in m.fields]}
                     for m in sorted(s.messages, key=lambda m: m.id)],
    }
    return json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=True)


def load(schema_path: Path, root: Path) -> Schema:
    """Read the schema (and the tfg_err.h it names, relative to root) and check everything."""
    try:
        raw = tomllib.loads(schema_path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise SchemaError(f"{schema_path.name}: {exc}") from exc
    _only(raw, {"protocol", "limits", "framing", "enums", "flags", "errors", "message"},
          schema_path.name)
    proto = _need(raw, "protocol", "schema", dict)
    _only(proto, {"version", "max_payload", "chunk_bytes", "doc"}, "protocol")
    version = _need(proto, "version", "protocol", int)
    max_payload = _need(proto, "max_payload", "protocol", int)
    chunk_bytes = _need(proto, "chunk_bytes", "protocol", int)
    if not 1 <= version <= 255 or not 16 <= max_payload <= 1024 or chunk_bytes > max_payload:
        raise SchemaError("protocol: need version 1..255, max_payload 16..1024, "
                          "chunk_bytes <= max_payload")
    enums: dict[str, Enum] = {}
    for key, is_flags in (("enums", False), ("flags", True)):
        for name, body in raw.get(key, {}).items():
            if name in enums:
                raise SchemaError(f"{key}.{name}: name already used")
            enums[name] = _load_enum(name, body, is_flags)
    err_raw = _need(raw, "errors", "schema", dict)
    _only(err_raw, {"source"}, "errors")
    err_source = _need(err_raw, "source", "errors", str)
    errors = load_errors(root / err_source)
    limits = _load_limits(raw.get("limits", {}))
    framing = _load_limits(raw.get("framing", {}), "framing")
    messages = [_load_message(m, k, enums, max_payload, chunk_bytes, limits)
                for k, m in enumerate(_need(raw, "message", "schema", list))]
    ids, names = {}, {}
    for m in messages:
        if m.id in ids:
            raise SchemaError(f"message '{m.name}': ID 0x{m.id:02X} already used by '{ids[m.id]}'")
        if m.name in names:
            raise SchemaError(f"message '{m.name}': name used twice")
        ids[m.id], names[m.name] = m.name, m
    for m in messages:
        if m.reply is not None and (m.reply not in names or names[m.reply].cls != "reply"):
            raise SchemaError(f"message '{m.name}': reply '{m.reply}' is not a reply message")
    s = Schema(version, max_payload, chunk_bytes, _doc(proto, "protocol"), enums, limits, framing,
               errors,
               sorted(messages, key=lambda m: m.id), err_source)
    s.canonical = _canonical(s)
    digest = hashlib.sha256(s.canonical.encode("ascii")).digest()
    s.sha256 = digest.hex()
    s.hash32 = int.from_bytes(digest[:4], "little")
    return s
