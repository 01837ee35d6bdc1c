# SPDX-License-Identifier: Apache-2.0
"""``tfg bench nn``: the int8 kernels' instruction counts on QEMU netduinoplus2 (STM32F405).

Runs ``tfg_nn_bench.elf`` (firmware/bench/stm32, built by ``make build`` into
build/stm32) under ``qemu-system-arm -icount shift=0``: 1 ns of virtual time
per instruction, so the image's SysTick deltas are instruction counts. The
image checks that the plain C and SIMD loops give the same bytes and exits
with that verdict. Cycles on a real Cortex-M4 are estimated from the
instruction counts (see CYCLES_PER_INSTR).
"""

from __future__ import annotations

import argparse
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path

from tfg.cli import args as cli_args
from tfg.cli import output

ELF_REL = Path("build/stm32/bench/stm32/tfg_nn_bench.elf")
CPU_HZ = 168_000_000
#: Cortex-M4 model of the SIMD inner loop (27 instructions per pass): LDR takes
#: 2 cycles when not back to back (5 per pass), the taken branch 3, the rest 1:
#: 34 cycles per 27 instructions, operands in SRAM, code in the flash cache.
CYCLES_PER_INSTR = 34 / 27

_LINE = re.compile(r"bench: (?P<name>\S+) path=(?P<path>\S+) (?P<unit>\w+)=(?P<work>\d+) "
                   r"instr=(?P<instr>\d+) per=(?P<per>[\d.]+)")
_CALIB = re.compile(r"calibration loop expected=(\d+) measured=(\d+)")


def add_parser(bench_sub: argparse._SubParsersAction) -> None:
    nn = bench_sub.add_parser(
        "nn", help="int8 kernels: instructions per MAC on QEMU netduinoplus2, C vs SIMD",
        description="Run the int8 kernel benchmark image under QEMU netduinoplus2 with "
                    "-icount shift=0 and report instructions per MAC (plain C and SMLAD "
                    "paths), per softmax element (table and fixed-point exp), and a cycle "
                    "estimate for a real Cortex-M4 at 168 MHz.")
    nn.add_argument("--elf", type=Path, default=None,
                    help=f"benchmark image (default {ELF_REL} in the repo)")
    nn.add_argument("--qemu", default="qemu-system-arm", help="QEMU binary")
    nn.add_argument("--timeout", type=cli_args.SECONDS, default=60.0, help="seconds (default 60)")
    nn.add_argument("--json", action="store_true", help="print results as JSON")
    nn.add_argument("--model", action="store_true",
                    help="the whole exported force network instead (tfg_force_net_bench.elf): "
                         "instructions per inference and per layer, ms at 168 MHz, flash, arena; "
                         "a passing run of the model in models/force_net is recorded in its "
                         "mcu_bench.json, which the model card quotes")
    nn.add_argument("--no-record", action="store_true",
                    help="with --model: do not write models/force_net/mcu_bench.json")
    nn.set_defaults(run=_run_nn)


def _default_elf() -> Path:
    for parent in Path(__file__).resolve().parents:
        if (parent / "firmware").is_dir():
            return parent / ELF_REL
    return Path.cwd() / ELF_REL


def _check_arm_elf(elf: Path) -> None:
    """ValueError (one line) unless elf is an ARM ELF32 whose loaded bytes are all there:
    QEMU would otherwise boot whatever it is and fail with a page of registers."""
    from tfg import fwimage

    data = elf.read_bytes()
    if data[:4] != b"\x7fELF":
        raise ValueError(f"{elf}: not an ELF image")
    try:
        fwimage.elf_segments(data)
    except (struct.error, IndexError):
        raise ValueError(f"{elf}: truncated or damaged ELF") from None
    except ValueError as exc:
        raise ValueError(f"{elf}: {exc}") from None


def run_qemu_image(elf: Path, qemu: str, timeout_s: float) -> tuple[int, str, str]:
    """Boot a benchmark ELF on netduinoplus2 with exact instruction time.

    Returns (exit code, output, the command line run)."""
    if not elf.exists():
        raise RuntimeError(f"{elf} not found: run `make build` (the STM32 cross build)")
    _check_arm_elf(elf)
    exe = shutil.which(qemu)
    if exe is None:
        raise RuntimeError(f"{qemu} not found: install qemu-system-arm")
    cmd = [exe, "-M", "netduinoplus2", "-nographic", "-monitor", "none", "-serial", "none",
           "-icount", "shift=0,sleep=off", "-semihosting-config", "enable=on,target=native",
           "-kernel", str(elf)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"the benchmark did not finish within {timeout_s:g} s") from None
    return proc.returncode, proc.stdout + proc.stderr, " ".join(cmd)


def run_bench(elf: Path, qemu: str = "qemu-system-arm", timeout_s: float = 60.0) -> dict:
    """Run the image; return {"calibration": ..., "kernels": [...], "bit_exact": bool}."""
    returncode, out, command = run_qemu_image(elf, qemu, timeout_s)
    kernels = []
    for m in _LINE.finditer(out):
        instr, work = int(m["instr"]), int(m["work"])
        cycles = instr * CYCLES_PER_INSTR
        kernels.append({"name": m["name"], "path": m["path"], "unit": m["unit"],
                        "work": work, "instr": instr, "instr_per_unit": instr / work,
                        "est_cycles": round(cycles), "est_us_168MHz": cycles / CPU_HZ * 1e6})
    calib = _CALIB.search(out)
    if not kernels or calib is None:
        raise RuntimeError(f"no benchmark output from {elf}: {out.strip()[-200:]}")
    bit_exact = "bench: PASS" in out and returncode == 0
    return {"elf": str(elf), "command": command, "bit_exact": bit_exact,
            "calibration": {"expected_instr": int(calib[1]), "measured_instr": int(calib[2])},
            "cycles_per_instr_model": CYCLES_PER_INSTR, "kernels": kernels}


def render(result: dict) -> str:
    cal = result["calibration"]
    lines = [f"QEMU netduinoplus2, -icount shift=0: instructions = SysTick ticks / 0.168 "
             f"(calibration loop {cal['measured_instr']} of {cal['expected_instr']})",
             f"{'kernel':<26} {'path':<7} {'work':>12} {'instr':>9} {'instr/unit':>10} "
             f"{'est. us':>8}"]
    for k in result["kernels"]:
        lines.append(f"{k['name']:<26} {k['path']:<7} {k['work']:>7} {k['unit']:<4} "
                     f"{k['instr']:>9} {k['instr_per_unit']:>10.2f} {k['est_us_168MHz']:>8.1f}")
    lines.append(f"est. us: instructions x {CYCLES_PER_INSTR:.3f} cycles / 168 MHz (Cortex-M4 "
                 "model of the SIMD loop; plain C loops run nearer 1.4 cycles/instruction)")
    lines.append("C and SIMD paths bit-exact on the M4: "
                 + ("yes" if result["bit_exact"] else "NO"))
    return "\n".join(lines)


def _run_nn(args: argparse.Namespace) -> int:
    if args.model:
        from tfg.cli import bench_force_net as bench_mod

        result = bench_mod.run_model_bench(args.elf or bench_mod.default_elf(), args.qemu,
                                           args.timeout)
        ok = result["pass"] and result["bit_exact"] and result["verified"]
        if not args.no_record:
            elf = f" --elf {args.elf}" if args.elf else ""
            note = bench_mod.write_record(result, bench_mod.model_dir(),
                                          f"tfg bench nn --model{elf}")
            print(note, file=sys.stderr)
    else:
        bench_mod = sys.modules[__name__]
        result = run_bench(args.elf or _default_elf(), args.qemu, args.timeout)
        ok = result["bit_exact"]
    if args.json:
        output.emit(result, indent=2)
    else:
        print(bench_mod.render(result))
    return 0 if ok else 1
