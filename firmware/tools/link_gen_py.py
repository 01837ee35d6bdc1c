# SPDX-License-Identifier: Apache-2.0
"""Render the host-link schema as Python: host/src/tfg/link/messages.py.

One dataclass per message (fields named with their units, enums as IntEnum, flags as IntFlag),
laid out by tfg.link.codec, plus the protocol constants and the tfg_err_t codes as ``Err``.
"""

from __future__ import annotations

import json

from link_schema import ERR_ENUM, TYPES, Enum, Field, Message, Schema

WIDTH = 100


def camel(name: str) -> str:
    return "".join(p[:1].upper() + p[1:] for p in name.split("_"))


def q(text: str) -> str:
    return json.dumps(text)


def doc_lines(text: str, indent: str) -> list[str]:
    """A docstring wrapped to WIDTH."""
    words, lines, cur = text.split(), [], ""
    room = WIDTH - len(indent)
    for w in words:
        if cur and len(cur) + 1 + len(w) > room - 3:
            lines.append(cur)
            cur = w
        else:
            cur = f"{cur} {w}" if cur else w
    lines.append(cur)
    if len(lines) == 1 and len(lines[0]) + 6 <= room:
        return [f'{indent}"""{lines[0]}"""']
    return [f'{indent}"""{lines[0]}', *[f"{indent}{ln}" for ln in lines[1:]], f'{indent}"""']


def enum_type(s: Schema, f: Field) -> str | None:
    if f.enum == ERR_ENUM:
        return "Err"
    if f.enum:
        return camel(f.enum)
    if f.flags:
        return camel(f.flags)
    return None


def py_type(s: Schema, f: Field) -> str:
    base = enum_type(s, f) or {"f32": "float", "bool": "bool"}.get(f.type, "int")
    if f.is_tail and f.type in ("u8", "i8"):
        return "bytes"
    if f.is_tail or f.count > 1:
        return f"tuple[{base}, ...]"
    return base


def default(s: Schema, f: Field) -> str:
    et = enum_type(s, f)
    if f.enum == ERR_ENUM:
        one = "Err.OK"
    elif f.enum:
        one = f"{et}.{s.enums[f.enum].values[0].name}"
    elif f.flags:
        one = f"{et}(0)"
    elif f.type == "bool":
        one = "False"
    else:
        lo = f.min if f.min is not None else 0
        hi = f.max if f.max is not None else 0
        v = min(max(0, lo), hi) if f.max is not None else max(0, lo)
        one = repr(float(v)) if f.type == "f32" else (f"0x{v:X}" if v > 0xFFFF else str(v))
    if f.is_tail:
        return 'b""' if f.type in ("u8", "i8") else "()"
    if f.count > 1:
        return "(" + ", ".join([one] * f.count) + ")"
    return one


def spec_field(s: Schema, f: Field) -> str:
    args = [q(f.name), q(f.type)]
    if f.count > 1:
        args.append(f"count={f.count}")
    if f.is_tail:
        args.append(f"max_count={f.max_count}")
    if f.min is not None:
        args.append(f"lo={f.min!r}" if f.type == "f32" else f"lo={f.min}")
    if f.max is not None:
        args.append(f"hi={f.max!r}" if f.type == "f32" else f"hi={f.max}")
    if f.enum:
        args.append(f"enum={enum_type(s, f)}")
    if f.flags:
        args.append(f"flags={enum_type(s, f)}")
    if f.unit:
        args.append(f"unit={q(f.unit)}")
    return f"F({', '.join(args)})"


def field_doc(f: Field) -> str:
    bits = []
    if f.unit:
        bits.append(f.unit if f.scale is None else f"{f.unit} x {f.scale:g}")
    if f.min is not None or f.max is not None:
        lo = f.min if f.min is not None else TYPES[f.type][3]
        hi = f.max if f.max is not None else TYPES[f.type][4]
        bits.append(f"{lo}..{hi}")
    if f.count > 1:
        bits.append(f"{f.count} values")
    if f.is_tail:
        bits.append(f"up to {f.max_count} values")
    return f"{f.name} ({', '.join(bits)}): {f.doc}" if bits else f"{f.name}: {f.doc}"


def render_enum(e: Enum) -> list[str]:
    base = "IntFlag" if e.is_flags else "IntEnum"
    out = [f"class {camel(e.name)}({base}):", *doc_lines(e.doc, "    "), ""]
    for v in e.values:
        value = f"1 << {v.value}" if e.is_flags else str(v.value)
        out.append(f"    {v.name} = {value}")
        out += doc_lines(v.doc, "    ")
    return out + ["", ""]


def wrap_para(text: str, first: str, hang: str) -> list[str]:
    lines, cur, fresh = [], first, True
    for w in text.split():
        if not fresh and len(cur) + 1 + len(w) > WIDTH:
            lines.append(cur)
            cur = hang + w
        else:
            cur = cur + w if fresh else f"{cur} {w}"
        fresh = False
    lines.append(cur)
    return lines


def render_message(s: Schema, m: Message) -> list[str]:
    name = camel(m.name)
    text = f"{m.doc} ({m.cls}, {m.direction.replace('_', ' ')}, ID 0x{m.id:02X})"
    out = ["@dataclass", f"class {name}(Message):"]
    out += wrap_para(text, '    """', "    ")
    out.append("")
    for f in m.fields:
        out += wrap_para(field_doc(f), "    ", "        ")
    out += ['    """', ""]
    reply = f"0x{s.message(m.reply).id:02X}" if m.reply else "None"
    spec = ["    SPEC: ClassVar[MsgSpec] = MsgSpec(",
            f"        0x{m.id:02X}, {q(m.name)}, MsgClass.{m.cls.upper()}, (",
            *[f"            {spec_field(s, f)}," for f in m.fields],
            f"        ), max_len={m.max_len}, reply_id={reply}, extensible={m.extensible})"]
    out += spec
    out.append("")
    for f in m.fields:
        out.append(f"    {f.name}: {py_type(s, f)} = {default(s, f)}")
    return out + ["", ""]


def render_py(s: Schema, command: str) -> str:
    out = [
        "# SPDX-License-Identifier: Apache-2.0",
        f"# GENERATED by `{command}` from firmware/link/tfg_link.schema.toml",
        f"# and {s.err_source}. Do not edit: change the schema and regenerate.",
        '"""Host link messages, generated from the schema shared with the firmware.',
        "",
        "Each message is a dataclass with ``encode() -> bytes`` (its payload) and",
        "``decode(payload)``; field names carry their units (force_mN, width_um, t_us). Values are",
        "raw wire integers; a field documented as ``unit x scale`` is raw * scale in that unit.",
        "u8/i8 variable arrays are ``bytes`` (i8 as two's complement); others are tuples.",
        '"""',
        "",
        "from __future__ import annotations",
        "",
        "from dataclasses import dataclass",
        "from enum import IntEnum, IntFlag",
        "from typing import ClassVar",
        "",
        "from tfg.link.codec import F, LinkError, Message, MsgClass, MsgSpec",
        "",
        f"PROTO_VERSION = {s.version}",
        '"""Protocol version in every frame header and in the handshake."""',
        f"SCHEMA_HASH = 0x{s.hash32:08X}",
        '"""First 4 bytes (little-endian) of SCHEMA_SHA256: the handshake compares it."""',
        f"SCHEMA_SHA256 = {q(s.sha256)}",
        '"""SHA-256 of the canonical JSON of the schema\'s wire content (not its doc strings)."""',
        f"MAX_PAYLOAD = {s.max_payload}",
        '"""Longest payload of any frame (bytes)."""',
        f"CHUNK_BYTES = {s.chunk_bytes}",
        '"""Data bytes per chunk of chunked transfers (bytes)."""',
        *[line for lim in s.limits.values()
          for line in (f"{lim.const} = {lim.value}", f'"""{lim.doc} ({lim.unit or "count"})."""')],
        *[line for c in s.framing.values()
          for line in (f"FRAMING_{c.const} = {c.value}", f'"""{c.doc} ({c.unit or "count"})."""')],
        "LIMITS: dict[str, int] = {",
        *[f"    {q(lim.name)}: {lim.const}," for lim in s.limits.values()],
        "}",
        '"""The schema\'s [limits] by name (raw units: the suffix of the name)."""',
        "",
        "",
        "class Err(IntEnum):",
        f'    """tfg_err_t: result and error codes, the same numbers as {s.err_source}."""',
        "",
    ]
    for e in s.errors:
        out.append(f"    {e.short} = {e.value}")
    out += ["", "", "ERR_DOC: dict[int, str] = {"]
    for e in s.errors:
        out.append(f"    Err.{e.short}: {q(e.doc)},")
    out += ["}", '"""What each error code means (one line, from tfg_err.h)."""', "", ""]
    for e in s.enums.values():
        out += render_enum(e)
    for m in s.messages:
        out += render_message(s, m)
    names = [camel(m.name) for m in s.messages]
    out += ["MESSAGES: dict[int, type[Message]] = {", *[f"    {n}.SPEC.id: {n}," for n in names],
            "}", '"""Message classes by ID."""', "", "",
            "def decode_payload(msg_id: int, payload: bytes | bytearray | memoryview) -> Message:",
            '    """The message with ID msg_id in payload; LinkError if unknown or malformed."""',
            "    cls = MESSAGES.get(msg_id)",
            "    if cls is None:",
            '        raise LinkError(Err.LINK_UNKNOWN_MSG, f"unknown message ID 0x{msg_id:02X}")',
            "    return cls.decode(payload)",
            "",
            "",
            "__all__ = ["]
    public = ["CHUNK_BYTES", "ERR_DOC", "Err", "LIMITS", "LinkError", "MAX_PAYLOAD", "MESSAGES",
              "Message", *[lim.const for lim in s.limits.values()],
              *[f"FRAMING_{c.const}" for c in s.framing.values()],
              "MsgClass", "PROTO_VERSION", "SCHEMA_HASH", "SCHEMA_SHA256", "decode_payload",
              *[camel(e.name) for e in s.enums.values()], *names]
    out += [f"    {q(n)}," for n in sorted(public)] + ["]"]
    return "\n".join(out) + "\n"
