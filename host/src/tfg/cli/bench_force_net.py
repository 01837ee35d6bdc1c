# SPDX-License-Identifier: Apache-2.0
"""``tfg bench nn --model``: the whole force network's cost on QEMU netduinoplus2.

Runs ``tfg_force_net_bench.elf`` (firmware/bench/stm32, built by ``make build``
into build/stm32) under ``qemu-system-arm -icount shift=0`` like ``tfg bench
nn``: instructions per whole inference and per layer, plain C and SIMD. The
network's flash (the model object's sections) and arena (the image's static
``g_arena``) come from the image's linker map, i.e. what was really linked.

Cycle estimate for a real STM32F405 at 168 MHz (no board here), per path:

    cycles = instructions x CYCLES_PER_INSTR + MACs / 16 x FLASH_WAIT_STATES

CYCLES_PER_INSTR is ``tfg bench nn``'s pipeline model of the SMLAD loop (34
cycles per 27 instructions: LDRs not back to back take 2, the taken branch
3; code hits the ART accelerator's instruction cache). The second term is
the weights' flash traffic: they are const data in flash, which needs 5 wait
states at 168 MHz (RM0090, 2.7-3.6 V); the ART's data cache has only 8
lines of 16 bytes, smaller than a conv layer's weights, so every 16-byte line
of weights is taken to miss once per use: each MAC reads one weight byte.
With the SIMD 256x196 layer (2.08 instr/MAC) this gives 2.9 cycles/MAC, at
or above the 2.4-2.8 cycles/MAC expected of SMLAD loops: the estimate errs on
the slow side. The floor
(1 cycle per instruction, the Cortex-M4 issues at most one) is printed too:
it bounds the time from below whatever the memory system does.
"""

from __future__ import annotations

import datetime
import json
import re
from pathlib import Path

from tfg.cli.bench_nn import CPU_HZ, CYCLES_PER_INSTR, run_qemu_image

ELF_REL = Path("build/stm32/bench/stm32/tfg_force_net_bench.elf")
MODEL_C_REL = Path("models/force_net/force_net_model.c")
MODEL_H_REL = Path("models/force_net/force_net_model.h")
RECORD_FORMAT = "tfg-mcu-bench/1"
FLASH_WAIT_STATES = 5
FLASH_LINE_BYTES = 16
#: The issue's targets (issue 6, "MCU cost").
TARGET_MS, AIM_MS = 1.0, 0.5
FLASH_BUDGET_B, ARENA_BUDGET_B = 128 * 1024, 32 * 1024
#: STM32F405 flash and SRAM address ranges (as size_report.py).
FLASH, SRAM = (0x0800_0000, 0x0810_0000), (0x2000_0000, 0x2002_0000)

_INFER = re.compile(r"bench: inference run=(?P<run>\d+) path=(?P<path>\w+) "
                    r"input_instr=(?P<input>\d+) net_instr=(?P<net>\d+) "
                    r"total_instr=(?P<total>\d+) force_mN=(?P<force>-?\d+) err=(?P<err>\d+)")
_SAME = re.compile(r"bench: inference run=(\d+) paths bit-exact: (\w+) c_mN=(-?\d+) "
                   r"simd_mN=(-?\d+)")
_LAYER = re.compile(r"bench: layer index=(?P<i>\d+) op=(?P<op>\w+) macs=(?P<macs>\d+) "
                    r"c_instr=(?P<c>\d+) simd_instr=(?P<simd>\d+)")
_NET = re.compile(r"bench: force_net layers=(\d+) macs=(\d+) arena_bytes=(\d+) "
                  r"arena_static_bytes=(\d+)")
_HASH = re.compile(r"bench: model hash=([0-9a-f]+) verify=(\w+) err=\d+ verify_instr=(\d+)")
_CALIB = re.compile(r"calibration loop expected=(\d+) measured=(\d+)")
# Input sections in a GNU ld map: " .name", then address, size and object on the same line
# or, for a long name, on the next one.
_MAP_NAME = re.compile(r"^ (\.\S+)$")
_MAP_ALLOC = re.compile(r"^(?: (\.\S+))?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)$")
_LAYER_NAME = re.compile(r"\{\.op = \d+u,.*\}, // (\w+)")


def _repo_root() -> Path:
    for parent in Path(__file__).resolve().parents:
        if (parent / "firmware").is_dir():
            return parent
    return Path.cwd()


def default_elf() -> Path:
    return _repo_root() / ELF_REL


def estimate_cycles(instr: int, macs: int) -> int:
    """Cortex-M4 cycles at 168 MHz for instr instructions doing macs MACs (module doc)."""
    lines = -(-macs // FLASH_LINE_BYTES)
    return round(instr * CYCLES_PER_INSTR + lines * FLASH_WAIT_STATES)


def _map_sections(map_text: str):
    """(name, address, size, object) of every input section the link kept."""
    body = map_text.split("Linker script and memory map", 1)[-1]
    pending = None
    for line in body.splitlines():
        named = _MAP_NAME.match(line)
        if named:
            pending = named[1]
            continue
        m = _MAP_ALLOC.match(line)
        name = m and (m[1] or pending)
        pending = None
        if m and name:
            yield name, int(m[2], 16), int(m[3], 16), m[4]


def map_footprint(map_text: str) -> dict:
    """Bytes the linked image gives the network: model data, kernel code, arena."""
    use = {"model_rodata": 0, "model_other": 0, "kernel_code": 0, "arena": 0}
    for name, addr, size, obj in _map_sections(map_text):
        if not FLASH[0] <= addr < FLASH[1] and not SRAM[0] <= addr < SRAM[1]:
            continue  # not loaded: debug info, attributes
        if obj.endswith("(force_net_model.c.obj)"):
            use["model_rodata" if name.startswith(".rodata") else "model_other"] += size
        elif re.search(r"\(nn_\w+\.c\.obj\)$", obj) and not name.startswith(".bss"):
            use["kernel_code"] += size  # executor, kernels, hash check: .text and their tables
        elif name == ".bss.g_arena":
            use["arena"] += size
    return use


def layer_names(model_c: Path) -> list[str]:
    """Layer names from the generated table's comments (empty if the file is not there)."""
    try:
        return _LAYER_NAME.findall(model_c.read_text())
    except OSError:
        return []


def parse(out: str) -> dict:
    """The image's semihosting lines -> inferences, layers, network figures, verdict."""
    net, hsh, calib = _NET.search(out), _HASH.search(out), _CALIB.search(out)
    if net is None or hsh is None or calib is None:
        raise RuntimeError(f"no force network benchmark output: {out.strip()[-300:]}")
    infer = [{"run": int(m["run"]), "path": m["path"], "input_instr": int(m["input"]),
              "net_instr": int(m["net"]), "total_instr": int(m["total"]),
              "force_mN": int(m["force"]), "err": int(m["err"])} for m in _INFER.finditer(out)]
    same = [m[2] == "yes" for m in _SAME.finditer(out)]
    layers = [{"index": int(m["i"]), "op": m["op"], "macs": int(m["macs"]),
               "c_instr": int(m["c"]), "simd_instr": int(m["simd"])}
              for m in _LAYER.finditer(out)]
    return {"hash": hsh[1], "verified": hsh[2] == "ok", "verify_instr": int(hsh[3]),
            "calibration": {"expected_instr": int(calib[1]), "measured_instr": int(calib[2])},
            "layers_n": int(net[1]), "macs": int(net[2]), "arena_bytes": int(net[3]),
            "arena_static_bytes": int(net[4]), "inferences": infer, "layers": layers,
            "bit_exact": bool(same) and all(same), "pass": "bench: PASS" in out}


def _path_summary(infer: list[dict], path: str, macs: int) -> dict:
    runs = [r for r in infer if r["path"] == path]
    if not runs:
        raise RuntimeError(f"no whole inference of the {path} path in the output")
    instr = max(r["total_instr"] for r in runs)  # the worst of the runs
    cycles = estimate_cycles(instr, macs)
    ms = cycles / CPU_HZ * 1e3
    return {"path": path, "runs": len(runs), "instr": instr,
            "instr_min": min(r["total_instr"] for r in runs),
            "input_instr": max(r["input_instr"] for r in runs),
            "net_instr": max(r["net_instr"] for r in runs),
            "est_cycles": cycles, "est_ms": ms, "max_rate_hz": 1e3 / ms,
            "floor_ms": instr / CPU_HZ * 1e3, "forces_mN": [r["force_mN"] for r in runs]}


def run_model_bench(elf: Path, qemu: str = "qemu-system-arm", timeout_s: float = 60.0) -> dict:
    """Run the image; return the parsed figures, the estimates and the footprint."""
    returncode, out, command = run_qemu_image(elf, qemu, timeout_s)
    result = parse(out)
    result["pass"] = result["pass"] and returncode == 0
    map_path = elf.with_suffix(".map")
    if not map_path.exists():
        raise RuntimeError(f"{map_path} not found: the footprint comes from the image's map")
    result["footprint"] = map_footprint(map_path.read_text())
    result["paths"] = [_path_summary(result["inferences"], p, result["macs"])
                       for p in ("c", "simd")]
    names = layer_names(_repo_root() / MODEL_C_REL)
    for layer in result["layers"]:
        i = layer["index"]
        layer["name"] = names[i] if len(names) == result["layers_n"] else f"layer{i}"
        layer["simd_est_us"] = estimate_cycles(layer["simd_instr"], layer["macs"]) / CPU_HZ * 1e6
    result.update({"elf": str(elf), "map": str(map_path), "command": command,
                   "cycles_per_instr_model": CYCLES_PER_INSTR,
                   "flash_wait_states": FLASH_WAIT_STATES})
    return result


def model_dir() -> Path:
    """The exported model the repo builds with (models/force_net)."""
    return _repo_root() / MODEL_C_REL.parent


def exported_hash(model_h: Path) -> str | None:
    """FORCE_NET_MODEL_HASH_HEX of a generated header, or None if it is not there."""
    try:
        m = re.search(r'_MODEL_HASH_HEX "([0-9a-f]+)"', model_h.read_text())
    except OSError:
        return None
    return m[1] if m else None


def record(r: dict, command: str, today: datetime.date | None = None) -> dict:
    """The figures the model card quotes (export.MCU_BENCH_FILE), from a passing run."""
    fp = r["footprint"]
    paths = {p["path"]: {k: p[k] for k in ("runs", "instr", "instr_min", "est_cycles",
                                             "floor_ms")} | {"est_ms": round(p["est_ms"], 4)}
             for p in r["paths"]}
    for p in paths.values():
        p["floor_ms"] = round(p["floor_ms"], 4)
    return {"format": RECORD_FORMAT, "model_hash": r["hash"], "command": command,
            "date": (today or datetime.date.today()).isoformat(),
            "machine": "QEMU netduinoplus2, -icount shift=0: exact instruction counts",
            "cycle_model": f"estimated as instructions x {CYCLES_PER_INSTR:.3f} + MACs/"
                           f"{FLASH_LINE_BYTES} x {FLASH_WAIT_STATES} flash wait states",
            "macs": r["macs"], "arena_static_bytes": fp["arena"],
            "model_flash_bytes": fp["model_rodata"] + fp["model_other"],
            "kernel_code_bytes": fp["kernel_code"], "bit_exact": r["bit_exact"],
            "c": paths["c"], "simd": paths["simd"]}


def write_record(r: dict, out_dir: Path, command: str) -> str:
    """Write out_dir/mcu_bench.json if r is a passing run of the model exported there; returns
    what happened, in one line."""
    from tfg.nn.export import MCU_BENCH_FILE

    want = exported_hash(out_dir / MODEL_H_REL.name)
    if not (r["pass"] and r["bit_exact"] and r["verified"]):
        return "not recorded: the run did not pass"
    if want != r["hash"]:
        return (f"not recorded: the image runs model {r['hash']}, {out_dir} exports {want} "
                "(rebuild the bench image)")
    path = out_dir / MCU_BENCH_FILE
    from tfg.fileio import write_atomic

    write_atomic(path, json.dumps(record(r, command), indent=2, sort_keys=True) + "\n")
    return f"recorded in {path} (run `tfg export` to put it in the model card)"


def _verdict(ok: bool) -> str:
    return "meets" if ok else "MISSES"


def render(r: dict) -> str:
    cal, fp = r["calibration"], r["footprint"]
    flash = fp["model_rodata"] + fp["model_other"]
    out = [f"force network {r['hash']} ({'hash verified' if r['verified'] else 'HASH BAD'}), "
           f"{r['layers_n']} layers, {r['macs']:,} MACs; QEMU netduinoplus2 -icount shift=0 "
           f"(calibration {cal['measured_instr']} of {cal['expected_instr']} instr)",
           f"{'layer':<14} {'op':<16} {'MACs':>7} {'C instr':>9} {'SIMD instr':>10} "
           f"{'SIMD/MAC':>8} {'est. us':>8}"]
    for x in r["layers"]:
        per = f"{x['simd_instr'] / x['macs']:.2f}" if x["macs"] else "-"
        out.append(f"{x['name']:<14} {x['op']:<16} {x['macs']:>7} {x['c_instr']:>9} "
                   f"{x['simd_instr']:>10} {per:>8} {x['simd_est_us']:>8.1f}")
    out.append("whole inference (raw inputs quantized + nn_net_run + output in mN), worst of "
               f"{r['paths'][0]['runs']} inputs:")
    for p in r["paths"]:
        out.append(f"  {p['path']:<4} {p['instr']:>9,} instr (inputs {p['input_instr']:,}, net "
                   f"{p['net_instr']:,}) -> {p['est_cycles']:,} cycles = {p['est_ms']:.3f} ms "
                   f"at 168 MHz, max {p['max_rate_hz']:.0f} Hz (floor {p['floor_ms']:.3f} ms); "
                   f"force {p['forces_mN']} mN")
    out.append(f"  estimate: cycles = instr x {CYCLES_PER_INSTR:.3f} + MACs/{FLASH_LINE_BYTES} x "
               f"{FLASH_WAIT_STATES} flash wait states (weights in flash); floor = 1 cycle/instr")
    simd = r["paths"][1]
    out.append(f"  target <= {TARGET_MS:g} ms (aim {AIM_MS:g} ms): SIMD "
               f"{_verdict(simd['est_ms'] <= TARGET_MS)} the target "
               f"({simd['est_ms'] / TARGET_MS:.2f} x), "
               f"{_verdict(simd['est_ms'] <= AIM_MS)} the aim")
    out.append(f"network flash: {flash:,} B model data ({fp['model_rodata']:,} B .rodata) "
               f"+ {fp['kernel_code']:,} B kernel/executor code, budget {FLASH_BUDGET_B:,} B: "
               f"{_verdict(flash + fp['kernel_code'] <= FLASH_BUDGET_B)}")
    out.append(f"arena: {fp['arena']:,} B static (header {r['arena_bytes']:,} B), budget "
               f"{ARENA_BUDGET_B:,} B: {_verdict(fp['arena'] <= ARENA_BUDGET_B)}")
    out.append(f"boot hash check: {r['verify_instr']:,} instr; C and SIMD paths bit-exact on the "
               f"M4: {'yes' if r['bit_exact'] else 'NO'}; {'PASS' if r['pass'] else 'FAIL'}")
    return "\n".join(out)
