# SPDX-License-Identifier: Apache-2.0
"""A virtual TF-Gripper on a pseudo-terminal: what ``tfg sim gripper`` serves.

``python -m hil_sim.virtual_gripper --object tomato`` prints the pty path as the first line of
stdout, then runs the host-compiled firmware in lockstep with the simulated servos, the gripper
plant and one object from ``hil_sim.plant.sample_object``, paced to the wall clock, until
SIGINT/SIGTERM. The pty carries the firmware's host link, so ``tfg info --port PATH`` (or any
``tfg.gripper.Gripper`` over ``SerialTransport``) drives it as it would a board on USB.

The object sits between the fingers with gap_mm of air on each side, as a user would place
it; the board is fresh (no stored calibration: the firmware's datasheet defaults).
"""

from __future__ import annotations

import argparse
import os
import select
import signal
import sys
import time
import tty
from collections.abc import Callable, Sequence
from typing import TextIO

from hil_sim.link_lockstep import LinkPort

#: Simulated time advanced per firmware step (ns): the link is serviced this often.
STEP_NS = 1_000_000
#: Longest wait for host bytes (s) when the simulation is on time.
TICK_S = 0.002
#: The same while the host has been silent for IDLE_AFTER_NS (s): the simulation then
#: catches up in one batch per wake-up instead of STEP_NS slices, which costs a third less
#: CPU for the same simulated time (fewer plant steps and calls across the library). Host
#: bytes still wake the loop at once; only telemetry to a silent listener leaves in batches.
IDLE_TICK_S = 0.02
#: Host silence (wall-clock ns) after which the loop counts as idle.
IDLE_AFTER_NS = 200_000_000
#: If the simulation falls further behind the wall clock than this (ns), it stops catching up
#: (a slow machine then runs the gripper slower than real time rather than in bursts).
MAX_LAG_NS = 200_000_000
#: Object names accepted besides the catalogue's own.
ALIASES = {"cherry_tomato": "tomato"}


def build_rig(obj: str | None = "tomato", seed: int = 0, gap_mm: float = 4.0):
    """The PlantRig a virtual gripper runs: obj a catalogue kind (or alias), None for empty."""
    from hil_sim.plant import sample_object
    from hil_sim.scenarios.grip_rig import PlantRig

    if obj is None:
        return PlantRig()
    params = sample_object(ALIASES.get(obj, obj), seed)
    return PlantRig(params, jaw_width_m=params.width_m + 2 * gap_mm * 1e-3)


def serve_virtual_gripper(obj: str | None = "tomato", seed: int = 0, realtime: bool = True, *,
                          gap_mm: float = 4.0, out: TextIO | None = None,
                          max_seconds: float | None = None,
                          on_ready: Callable[[str], None] | None = None,
                          load_cell: bool = False) -> int:
    """Serve a virtual gripper on a new pty until SIGINT/SIGTERM (or max_seconds). Returns 0.

    obj: object kind between the fingers (None: empty); seed: its draw; realtime: pace the
    simulation to the wall clock (else run as fast as the CPU allows); out: where the path line
    goes (stdout); on_ready: called with the path once it is printed (to say more).
    load_cell: a simulated load cell in the jaws instead of obj, its HX711 board served on a
    second pty whose path is the second line of out (hil_sim.load_cell_pty)."""
    out = sys.stdout if out is None else out
    cell = None
    if load_cell:
        from hil_sim.load_cell_pty import LoadCellPty
        from hil_sim.plant import LoadCellParams
        from hil_sim.scenarios.grip_rig import PlantRig

        rig = PlantRig(jaw_width_m=LoadCellParams().block_width_m + 2 * gap_mm * 1e-3,
                       tactile=False)
        cell = LoadCellPty(rig, seed)
    else:
        rig = build_rig(obj, seed, gap_mm)
    port = LinkPort(rig.fw)
    port.reset(attached=False)
    rig.start()
    port.reset(attached=True)  # a pty is always "plugged in"
    master, slave = os.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)
    # Our own end closed: the master then reads as hung up while no program has the pty
    # open, and the simulation pauses meanwhile (see _loop).
    os.close(slave)
    # Never block on a full pty: with no client reading, telemetry is simply dropped.
    os.set_blocking(master, False)
    stop = {"flag": False}

    def on_signal(_signum, _frame) -> None:
        stop["flag"] = True

    old = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        print(path, file=out, flush=True)
        if cell is not None:
            print(cell.path, file=out, flush=True)
        if on_ready is not None:
            on_ready(path)
        _loop(rig, port, master, realtime, stop, max_seconds, pause_unobserved=True)
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        os.close(master)
        if cell is not None:
            cell.close()
    return 0


class PtyGripper:
    """A virtual gripper served on a pty by a background thread, for tests and scripts.

        with PtyGripper(link="/tmp/gripper0") as vg:   # link: a stable name for the pty
            g = Gripper(SerialTransport("/tmp/gripper0"), reconnect=True)
            vg.unplug(); vg.plug()                       # the port vanishes, then comes back

    The firmware and plant keep running across unplug/plug (a USB cable pulled and put back
    on a powered board); plug() makes a new pty and points the link at it.
    """

    def __init__(self, rig=None, *, link: str | None = None, realtime: bool = True) -> None:
        self.rig = build_rig(None) if rig is None else rig
        self.link = link
        self.realtime = realtime
        self.port = LinkPort(self.rig.fw)
        self.port.reset(attached=False)
        self.rig.start()
        self.port.reset(attached=True)
        self.path: str | None = None
        self._thread = None
        self._stop: dict = {"flag": False}
        self._fds: tuple[int, int] | None = None

    def plug(self) -> str:
        """Serve on a new pty; returns the path the host opens (the link, if one was given)."""
        import threading

        if self._thread is not None:
            return self.path or ""
        master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(master, False)
        self._fds = (master, slave)
        self.path = os.ttyname(slave)
        if self.link is not None:
            tmp = self.link + ".new"
            if os.path.lexists(tmp):
                os.unlink(tmp)
            os.symlink(self.path, tmp)
            os.replace(tmp, self.link)
        self._stop = {"flag": False}
        self._thread = threading.Thread(
            target=_loop, args=(self.rig, self.port, master, self.realtime, self._stop, None),
            daemon=True)
        self._thread.start()
        return self.link or self.path

    def unplug(self) -> None:
        """Stop serving and close the pty: the host's port vanishes."""
        if self._thread is None:
            return
        self._stop["flag"] = True
        self._thread.join()
        self._thread = None
        if self.link is not None and os.path.lexists(self.link):
            os.unlink(self.link)
        for fd in self._fds or ():
            os.close(fd)
        self._fds = None

    def __enter__(self) -> PtyGripper:
        self.plug()
        return self

    def __exit__(self, *exc: object) -> None:
        self.unplug()


def _restart(port: LinkPort) -> None:
    """The firmware asked for a reboot/bootloader: here the simulation goes on, but the host
    link starts over (buffers emptied), as a board's USB re-enumerating would."""
    kind = {1: "reboot", 2: "bootloader"}.get(port.restart_request, "restart")
    print(f"virtual gripper: firmware asked for a {kind}; the simulation keeps running",
          file=sys.stderr, flush=True)
    port.reset(attached=True)


def _has_client(master: int) -> bool:
    """Whether some program has the pty open (the master reads as hung up otherwise)."""
    poller = select.poll()
    poller.register(master, select.POLLIN)
    return not any(ev & select.POLLHUP for _, ev in poller.poll(0))


def _loop(rig, port: LinkPort, master: int, realtime: bool, stop: dict,
          max_seconds: float | None, pause_unobserved: bool = False) -> None:
    """Run the simulation against the pty until stop or max_seconds. pause_unobserved:
    while no program has the pty open the simulated clock stops (nothing runs, no CPU),
    and it goes on from where it stopped when one opens it."""
    wall0 = time.monotonic_ns()
    sim0 = rig.now_ns
    deadline = None if max_seconds is None else wall0 + int(max_seconds * 1e9)
    inbox = bytearray()  # host bytes the firmware's receive buffer had no room for yet
    last_host_ns = wall0  # wall clock of the last host bytes
    while not stop["flag"]:
        wall = time.monotonic_ns()
        if deadline is not None and wall >= deadline:
            break
        if pause_unobserved and not _has_client(master):
            time.sleep(IDLE_TICK_S)
            wall0 += time.monotonic_ns() - wall  # the clock stood still meanwhile
            last_host_ns = time.monotonic_ns()
            continue
        target = sim0 + (wall - wall0) if realtime else rig.now_ns + STEP_NS
        if target - rig.now_ns > MAX_LAG_NS:
            sim0 += target - rig.now_ns - MAX_LAG_NS
            target = rig.now_ns + MAX_LAG_NS
        idle = realtime and not inbox and wall - last_host_ns > IDLE_AFTER_NS
        tick_s = IDLE_TICK_S if idle else TICK_S
        wait_s = tick_s if realtime and target - rig.now_ns < STEP_NS else 0.0
        try:
            ready, _, _ = select.select([master], [], [], wait_s)
        except InterruptedError:
            continue
        if ready:
            got = _read(master)
            if got:
                inbox += got
                last_host_ns = time.monotonic_ns()
        if idle and not inbox:
            # Nothing to answer: catch up in one batch to where the wall clock now is.
            now_target = sim0 + (time.monotonic_ns() - wall0)
            rig.rig.run_until(min(now_target, rig.now_ns + MAX_LAG_NS))
            _write(master, port.take())
            if port.restart_request:
                _restart(port)
            continue
        # Step in STEP_NS slices so replies leave within a step of being produced.
        while rig.now_ns < target and not stop["flag"]:
            if inbox:
                del inbox[:port.put(bytes(inbox))]
            rig.rig.run_until(min(target, rig.now_ns + STEP_NS))
            _write(master, port.take())
            if port.restart_request:
                _restart(port)


def _read(master: int) -> bytes:
    try:
        return os.read(master, 4096)
    except (BlockingIOError, OSError):
        return b""  # EIO: nobody has the pty open


def _write(master: int, data: bytes) -> None:
    if not data:
        return
    try:
        os.write(master, data)
    except OSError:
        pass  # full or nobody listening: telemetry is dropped, as on a stalled USB pipe


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser(prog: str = "python -m hil_sim.virtual_gripper") -> argparse.ArgumentParser:
    ap = _OneLineParser(
        prog=prog,
        description="Serve a virtual TF-Gripper (host-compiled firmware + simulated servos, "
                    "plant and object) on a pseudo-terminal. Prints the pty path as the first "
                    "line of stdout; stop with Ctrl-C or SIGTERM.")
    add_arguments(ap)
    ap.add_argument("--no-realtime", action="store_true",
                    help="run the simulation as fast as the CPU allows")
    return ap


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The options `tfg sim gripper` shares with this module's command line."""
    from hil_sim.plant.catalog import KINDS

    kinds = sorted(set(KINDS) | set(ALIASES) | {"none"})
    ap.add_argument("--object", default="tomato", choices=kinds, metavar="NAME",
                    help=f"object between the fingers: {', '.join(kinds)} (default tomato)")
    ap.add_argument("--seed", type=int, default=0,
                    help="seed of the object's draw (size, stiffness; default 0)")
    ap.add_argument("--gap-mm", type=float, default=4.0,
                    help="air between each finger and the object at start, mm (default 4)")
    ap.add_argument("--load-cell", action="store_true",
                    help="a simulated load cell (20 mm block) in the jaws instead of the "
                         "object, its HX711 board on a second pty (printed second): for "
                         "`tfg calib force --port P --gauge serial --gauge-port G`")


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if not 0.0 <= args.gap_mm <= 30.0:
        print("hil_sim.virtual_gripper: error: --gap-mm must be in 0..30", file=sys.stderr)
        return 2
    obj = None if args.object == "none" else args.object
    return serve_virtual_gripper(obj, args.seed, not args.no_realtime, gap_mm=args.gap_mm,
                                 load_cell=args.load_cell)


if __name__ == "__main__":
    raise SystemExit(main())
