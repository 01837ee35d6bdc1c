# SPDX-License-Identifier: Apache-2.0
"""The gripper, from the host: ``Gripper(transport)``.

    from tfg.gripper import Gripper
    from tfg.link.transport import SerialTransport  # or the simulator's LockstepTransport

    g = Gripper(SerialTransport("/dev/ttyACM0"))
    info = g.connect()          # handshake; refuses another schema or protocol version
    g.grasp(5.0)                # close, then hold 5 N
    g.wait(0.5)                 # let time pass, reading telemetry
    print(g.state())            # GripperState, SI-ish units (N, mm, mm/s, degC)
    g.release()

Commands wait for their ack and raise ``CommandRefused`` (the firmware's reason) or
``LinkTimeout``; a command that got no answer is sent again with the same sequence number, which
the firmware answers without executing it twice. Every error is one line of text.
"""

from __future__ import annotations

import logging
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace

from tfg.link import messages as msgs
from tfg.link.codec import LinkError, MsgClass
from tfg.link.framing import Direction, FrameDecoder, FrameEncoder
from tfg.link.messages import PROTO_VERSION, SCHEMA_HASH, Err, Fault, GraspState
from tfg.link.transport import Transport, TransportClosed
from tfg.tactile.link_frames import ChunkAssembler
from tfg.tactile.stream import TactileFrame

log = logging.getLogger(__name__)

TACTILE_FRAMES_KEPT = 256  # full tactile frames kept until tactile_frames() takes them
DELIM_BYTE = bytes([msgs.FRAMING_DELIM])  # ends a frame on the wire (COBS)
KEEPALIVE_S = 0.25  # the firmware's host watchdog is 1 s: say we are here well within it


class GripperError(RuntimeError):
    """Anything that went wrong talking to the gripper (one-line message)."""


class HandshakeError(GripperError):
    """The device is not one this host can drive (schema, protocol, not answering)."""


class LinkTimeout(GripperError):
    """No answer within the timeout, retries included."""


class PortVanished(GripperError):
    """The port went away (unplugged, powered off, `tfg sim` stopped) and was not regained."""


class DeviceRestarted(GripperError):
    """The gripper restarted (or another host took it over) while the port was away: a new
    session, so a command in flight is not sent again on its own."""


class CommandRefused(GripperError):
    """The firmware refused a command; ``err`` is the tfg_err_t code, ``detail`` its value."""

    def __init__(self, command: str, err: int, detail: int) -> None:
        self.command, self.err, self.detail = command, err, detail
        try:
            name = Err(err).name
        except ValueError:
            name = str(err)
        super().__init__(f"{command} refused by the gripper: {name}{_explain(err, detail)}")


def _explain(err: int, detail: int) -> str:
    if err == Err.LIMIT_FORCE:
        return f" (above the force ceiling of {detail / 1000:g} N)"
    if err == Err.LIMIT_FORCE_FLOOR:
        return f" (below the smallest force, {detail / 1000:g} N)"
    if err == Err.LINK_UNKNOWN_MSG:
        return " (this firmware does not implement it)"
    if err == Err.GRASP_NOT_READY:
        return " (servos not running yet)"
    if err == Err.GRASP_MODE:
        return (f" (not in this control mode: the gripper is in {_mode_name(detail)} mode; "
                "`tfg mode force` or `tfg mode position` switches)")
    if err == Err.LINK_UNSUPPORTED:
        return " (not offered by this firmware build)"
    if err in (Err.NN_ARG, Err.NN_ARENA, Err.NN_SCHEMA, Err.NN_MODEL_HASH):
        return (" (the on-board force network failed its boot check: flash a firmware built "
                "with an intact models/force_net)")
    if err == Err.CAL_STAGE_LENGTH:
        return f" (chunks missing or out of order: {detail} bytes staged)"
    if err == Err.CAL_STAGE_CRC:
        return " (the blob was damaged on the way: CRC-32 differs)"
    if err == Err.GRASP_BLOCKED:
        return " (the move stopped short of its target: something is in the way)"
    if err == Err.GRIP_FAULT_ACTIVE:
        return f" (cause still present: {Fault(detail & 0xFFFFFFFF)!r})"
    return ""


def _mode_name(mode: int) -> str:
    try:
        return msgs.Mode(mode).name
    except ValueError:
        return str(mode)


@dataclass(frozen=True)
class DeviceInfo:
    """Who answered the handshake."""

    fw_version: str
    proto_version: int
    schema_hash: int
    unit_serial: str
    calib_id: int
    model_hash: int
    control_period_us: int
    capabilities: int = 0  # Capability bits (USB, UART_LINK, FORCE_NET, BOOTLOADER, ...)
    uptime_ms: int = 0  # device time since its firmware started, at the handshake (ms)


@dataclass(frozen=True)
class MoveResult:
    """How a position-mode move (Gripper.move_to) ended."""

    arrived: bool     # True: at the target; False: blocked short of it
    width_mm: float   # width when it ended (mm)
    force_N: float    # grip force estimate then (N): at most the move's ceiling when blocked


@dataclass(frozen=True)
class GripperState:
    """One state telemetry sample. Index 0 is the left finger, 1 the right."""

    t_s: float                    # device time of the sample (s, wraps after ~71 min)
    grasp_state: str              # GraspState name
    fault_flags: Fault            # latched faults
    target_force_N: float         # force the controller aims for (N)
    force_N: float                # estimated grip force (N)
    ceiling_N: float              # ceiling in effect (N)
    width_mm: float               # opening between the fingers (mm)
    finger_vel_mm_s: tuple[float, float]  # closing positive (mm/s)
    servo_temp_C: tuple[float, float]     # servo temperatures (degC)
    goal_pwm: tuple[int, int]     # PWM sent to each servo (counts)
    slip_score: float             # 0..1
    last_cmd_seq: int             # sequence number of the last command applied
    tlm_dropped: int              # telemetry frames the device dropped (wraps at 65536)
    # Tactile features per pad (0 left, 1 right), from the firmware's signal chain:
    tact_sum: tuple[int, int] = (0, 0)            # processed counts summed over the pad
    tact_contact_taxels: tuple[int, int] = (0, 0)  # taxels in contact (count)
    tact_centroid: tuple[tuple[float, float], ...] = ()  # (row, col) in taxels; NaN: empty
    mode: str = "FORCE"           # control mode (Mode name; ADAPTIVE: the network adapts)

    @classmethod
    def from_msg(cls, m: msgs.State, t_us: int) -> GripperState:
        return cls(t_us / 1e6, GraspState(m.grasp_state).name, Fault(m.fault_flags),
                   m.target_force_mN / 1000, m.est_force_mN / 1000, m.ceiling_mN / 1000,
                   m.width_um / 1000, tuple(v / 1000 for v in m.finger_vel_um_s),
                   tuple(t / 10 for t in m.servo_temp_dC), tuple(m.goal_pwm),
                   m.slip_score_permille / 1000, m.last_cmd_seq, m.tlm_dropped,
                   tact_sum=tuple(m.tact_sum), tact_contact_taxels=tuple(m.tact_contact_taxels),
                   tact_centroid=tuple((_q8(r), _q8(c)) for r, c in
                                       zip(m.tact_centroid_row_q8, m.tact_centroid_col_q8,
                                           strict=True)),
                   mode=_mode_name(m.mode))


def _q8(v: int) -> float:
    # 0xFFFF: nothing presses the pad (firmware/app/tactile_link.h).
    return float("nan") if v == 0xFFFF else v / 256.0


class Gripper:
    """A TF-Gripper over a Transport. reply_timeout_s is on the transport's clock.

    reconnect: when the port vanishes (unplug, power cycle), wait up to reconnect_timeout_s
    for it to come back (Transport.reopen), handshake again, restore the telemetry rate and
    go on; without it a vanished port raises PortVanished."""

    def __init__(self, transport: Transport, *, reply_timeout_s: float = 0.1,
                 retries: int = 3, reconnect: bool = False,
                 reconnect_timeout_s: float = 10.0) -> None:
        self.t = transport
        self.reply_timeout_s = reply_timeout_s
        self.retries = retries
        self.auto_reconnect = reconnect
        self.reconnect_timeout_s = reconnect_timeout_s
        self.reconnects = 0
        self.resyncs = 0  # times the link fell silent with the port there and came back
        self._telemetry_cfg: msgs.TelemetryConfig | None = None
        self._enc = FrameEncoder()
        self._dec = FrameDecoder(Direction.TO_HOST)
        self._replies: list[tuple[int, msgs.Message]] = []  # (device t_us, reply)
        self._dev_t_us: int | None = None  # device clock of the newest frame read (us)
        self._hello_t_us = 0  # device clock of the handshake reply (us)
        self._restore_pending = False  # telemetry rate to restore after a regained port
        self._in_flight: str | None = None  # the command being sent (outermost request)
        self._latest: GripperState | None = None
        self._events: list[msgs.Event] = []
        self._subscribers: list[Callable[[GripperState], None]] = []
        self._last_tx = transport.clock()
        self.info: DeviceInfo | None = None
        self.states_seen = 0
        self._tactile = ChunkAssembler()  # tactile_chunk telemetry -> whole frames
        self._tactile_frames: list[TactileFrame] = []
        self.link_status: msgs.LinkStatus | None = None  # the device's latest link counters

    # -- plumbing ------------------------------------------------------------------------------
    def _where(self) -> str:
        port = getattr(self.t, "port", None)
        return port if isinstance(port, str) else "the gripper's port"

    def _vanished(self, exc: TransportClosed) -> None:
        """The port is gone: regain it (reconnect=True) or say so in one line. With a command
        in flight the telemetry rate is restored after its answer (so that answer is still
        the device's last one)."""
        if not self.auto_reconnect:
            raise PortVanished(f"{self._where()} vanished (unplugged or powered off?): "
                               f"{exc}") from None
        if self._in_flight is not None:
            self._regain()
        else:
            self.reconnect()

    def _read(self, timeout_s: float) -> bytes:
        try:
            return self.t.read(4096, timeout_s)
        except TransportClosed as exc:
            self._vanished(exc)
            return b""

    def _write(self, wire: bytes) -> None:
        try:
            self.t.write(wire)
        except TransportClosed as exc:
            self._vanished(exc)
            self.t.write(wire)  # the same frame (same sequence number) on the regained port

    def _pump(self, timeout_s: float) -> None:
        data = self._read(timeout_s)
        for frame in self._dec.feed(data):
            self._dev_t_us = frame.t_us
            try:
                m = frame.message()
            except LinkError:
                continue  # malformed payload from a newer firmware: ignore, counted by nobody
            if isinstance(m, msgs.State):
                self._latest = GripperState.from_msg(m, frame.t_us)
                self.states_seen += 1
                for cb in list(self._subscribers):
                    cb(self._latest)
            elif isinstance(m, msgs.Event):
                self._events.append(m)
            elif isinstance(m, msgs.TactileChunk):
                done = self._tactile.feed(m)
                if done is not None:
                    self._tactile_frames.append(done)
                    del self._tactile_frames[:-TACTILE_FRAMES_KEPT]  # nobody reading: newest
            elif isinstance(m, msgs.LinkStatus):
                self.link_status = m
            elif m.SPEC.cls == MsgClass.REPLY:
                self._replies.append((frame.t_us, m))

    def _take_reply(self, want: type, cmd_seq: int) -> msgs.Message | None:
        for i, (t_us, m) in enumerate(self._replies):
            if isinstance(m, msgs.Ack) and m.cmd_seq == cmd_seq:
                del self._replies[i]
                return m
            if isinstance(m, want) and want is not msgs.Ack:
                del self._replies[i]
                if isinstance(m, msgs.HelloReply):
                    self._hello_t_us = t_us
                return m
        return None

    def _request(self, msg: msgs.Message, want: type = msgs.Ack) -> msgs.Message:
        if self._in_flight is not None:
            return self._request_once(msg, want)
        self._in_flight = msg.SPEC.name
        try:
            return self._request_once(msg, want)
        finally:
            self._in_flight = None

    def _request_once(self, msg: msgs.Message, want: type) -> msgs.Message:
        name = msg.SPEC.name
        wire = self._enc.frame(msg)
        seq = (self._enc.next_seq - 1) & 0xFFFF
        epoch = self.reconnects
        for attempt in range(1 + self.retries):
            # After a regained port the same frame goes again (same sequence number): the
            # device, still in our session (reconnect checked), answers a command it already
            # had with its first answer and does not run it twice. A retry starts with a
            # delimiter: bytes the device took for the start of a frame (noise on the line)
            # end there, instead of swallowing this frame too.
            self._write(wire if attempt == 0 else DELIM_BYTE + wire)
            regained = self.reconnects != epoch
            epoch = self.reconnects
            self._last_tx = self.t.clock()
            end = self.t.clock() + self.reply_timeout_s
            while True:
                got = self._take_reply(want, seq)
                if got is not None:
                    if regained:
                        self._after_regain(name, got)
                    return got
                left = end - self.t.clock()
                if left <= 0 or self.reconnects != epoch:
                    break
                self._pump(left)
        raise LinkTimeout(f"{name}: no answer from the gripper after {1 + self.retries} tries "
                          f"({self.reply_timeout_s:g} s each)")

    def _command(self, msg: msgs.Message) -> msgs.Ack:
        ack = self._request(msg)
        if not isinstance(ack, msgs.Ack):
            raise GripperError(f"{msg.SPEC.name}: unexpected reply {ack.SPEC.name}")
        if ack.err != Err.OK:
            log.debug("%s refused: %s (detail %d)", msg.SPEC.name, Err(ack.err).name, ack.detail)
            raise CommandRefused(msg.SPEC.name, int(ack.err), ack.detail)
        log.debug("%s applied (seq %d)", msg.SPEC.name, ack.cmd_seq)
        return ack

    # -- session -------------------------------------------------------------------------------
    def _hello(self) -> msgs.Message:
        try:
            return self._request(msgs.Hello(PROTO_VERSION, SCHEMA_HASH), msgs.HelloReply)
        except LinkTimeout as exc:
            raise HandshakeError("no TF-Gripper answered the handshake (wrong port, or the "
                                 "firmware is not running)") from exc

    def connect(self) -> DeviceInfo:
        """Handshake; HandshakeError unless the device speaks exactly this host's schema."""
        return self._accept_hello(self._hello())

    def _accept_hello(self, r: msgs.Message) -> DeviceInfo:
        if isinstance(r, msgs.Ack):
            raise HandshakeError(f"device refused the handshake: {Err(r.err).name}")
        fw = f"{r.fw_version_major}.{r.fw_version_minor}.{r.fw_version_patch}"
        if r.proto_version != PROTO_VERSION or r.schema_hash != SCHEMA_HASH:
            raise HandshakeError(
                f"gripper firmware {fw} speaks link protocol {r.proto_version} schema "
                f"0x{r.schema_hash:08X}, this tfg speaks protocol {PROTO_VERSION} schema "
                f"0x{SCHEMA_HASH:08X}: flash the firmware built with this tfg (`tfg flash`) "
                f"or install the tfg release that matches firmware {fw}")
        serial = _serial_text(bytes(r.unit_serial))
        self.info = DeviceInfo(fw, r.proto_version, r.schema_hash, serial, r.calib_id,
                               r.model_hash, r.control_period_us, int(r.capabilities),
                               r.uptime_ms)
        log.info("handshake: %s, firmware %s, schema 0x%08X, calibration %d, up %d ms",
                 serial, fw, r.schema_hash, r.calib_id, r.uptime_ms)
        return self.info

    def _device_uptime_ms(self) -> int:
        """The device's uptime as of the newest frame read (ms): the handshake's, plus what
        its clock (frame timestamps, 32-bit us) advanced since."""
        if self.info is None:
            return 0
        ran_us = ((self._dev_t_us or self._hello_t_us) - self._hello_t_us) & 0xFFFFFFFF
        return self.info.uptime_ms + ran_us // 1000

    def reconnect(self, timeout_s: float | None = None) -> DeviceInfo:
        """Re-open the port (waiting up to timeout_s, default reconnect_timeout_s, for it to
        come back), handshake again and restore the telemetry rate. PortVanished if the port
        does not come back, HandshakeError if something else answers there now,
        DeviceRestarted if the gripper restarted meanwhile (a new session)."""
        info = self._regain(timeout_s)
        self._restore()
        return info

    def _regain(self, timeout_s: float | None = None) -> DeviceInfo:
        """Re-open and handshake in the same session: the frame numbering goes on (no SYNC),
        so the device's duplicate window still covers the frames sent before the port went.
        DeviceRestarted if the device's uptime went back (it restarted) or it no longer knows
        our numbering (another host took over); the handshake is then done anew, so the
        Gripper can go on once the caller has looked at the gripper."""
        timeout_s = self.reconnect_timeout_s if timeout_s is None else timeout_s
        pending = self._in_flight
        before, old = self._device_uptime_ms(), self.info
        reopen = getattr(self.t, "reopen", None)
        if reopen is None:
            raise PortVanished(f"{self._where()} vanished and this transport cannot re-open")
        if not reopen(timeout_s):
            raise PortVanished(f"{self._where()} vanished and did not come back within "
                               f"{timeout_s:g} s (plug it in again, or re-run)")
        self._dec = FrameDecoder(Direction.TO_HOST)
        self._replies.clear()
        self.reconnects += 1
        log.warning("%s came back: handshaking again (reconnect %d)", self._where(),
                    self.reconnects)
        self._restore_pending = self._telemetry_cfg is not None
        return self._same_session(self._hello(), pending, before, old)

    def _same_session(self, r: msgs.Message, pending: str | None, before: int,
                      old: DeviceInfo | None) -> DeviceInfo:
        """Accept the handshake reply r after the link was lost, checking that the device is
        still the one, in the session, it was (before: its uptime then, ms)."""
        why = None
        if isinstance(r, msgs.Ack) and r.err == Err.LINK_STALE:
            why = "another host used it meanwhile"
            self._enc = FrameEncoder(self._enc.next_seq)  # SYNC: a new session
            r = self._hello()
        info = self._accept_hello(r)
        if old is not None and info.unit_serial != old.unit_serial:
            why = f"another gripper ({info.unit_serial}) answers there now"
        elif old is not None and info.uptime_ms + 2 < before:  # 2 ms: both sides round down
            why = (f"it restarted (up {info.uptime_ms / 1000:.1f} s, was "
                   f"{before / 1000:.1f} s)")
        if why is not None:
            self._restore()
            raise DeviceRestarted(self._restarted_text(why, pending))
        return info

    def _ride_out_silence(self) -> None:
        """The gripper stopped answering while its port stayed (line noise swallowing the
        frames both ways, a stalled pipe): handshake again until it answers, for up to
        reconnect_timeout_s as after an unplug, then restore the telemetry rate."""
        before, old = self._device_uptime_ms(), self.info
        end = self.t.clock() + self.reconnect_timeout_s
        log.warning("%s: no answer; waiting for the gripper to answer again (up to %g s)",
                    self._where(), self.reconnect_timeout_s)
        while True:
            try:
                r = self._request(msgs.Hello(PROTO_VERSION, SCHEMA_HASH), msgs.HelloReply)
                break
            except LinkTimeout:
                if self.t.clock() >= end:
                    raise LinkTimeout(
                        f"{self._where()}: the gripper has not answered for "
                        f"{self.reconnect_timeout_s:g} s though the port is there (line "
                        "noise on the cable, or its firmware stopped?)") from None
        self.resyncs += 1
        log.warning("%s answers again: resynchronised (%d)", self._where(), self.resyncs)
        self._restore_pending = self._telemetry_cfg is not None
        self._same_session(r, None, before, old)
        self._restore()

    def _restarted_text(self, why: str, pending: str | None) -> str:
        lost = (f"`{pending}` was not sent again (it may or may not have run)"
                if pending and pending != "hello" else "its grasp and settings are gone")
        return (f"{self._where()} came back as a new session, {why}: {lost}; check the "
                f"gripper, then command it again")

    def _restore(self) -> None:
        """Telemetry rate of the session, after a regained port (once)."""
        if self._restore_pending and self._telemetry_cfg is not None:
            self._restore_pending = False
            self._command(self._telemetry_cfg)
        self._restore_pending = False

    def _after_regain(self, name: str, got: msgs.Message) -> None:
        """The answer to a frame re-sent on a regained port: STALE means the device no longer
        knows the frame's number (a restart the uptime did not show); then the rate."""
        if isinstance(got, msgs.Ack) and got.err == Err.LINK_STALE:
            self._restore()
            raise DeviceRestarted(self._restarted_text("the frame was older than its window",
                                                       name))
        self._restore()

    def close(self) -> None:
        self.t.close()

    # -- commands (SI units in, mN/um on the wire) ---------------------------------------------
    def grasp(self, force_N: float, ceiling_N: float | None = None, speed: float = 0.0,
              width_hint: float | None = None) -> None:
        """Close at speed (mm/s, 0 = default) until contact, then hold force_N (N), never above
        ceiling_N (N; None = the device's own); width_hint: expected object width (mm)."""
        self._command(msgs.Grasp(_mN(force_N), _mN(ceiling_N or 0.0), _int(speed, "speed"),
                                 _um(width_hint or 0.0)))

    def set_force(self, force_N: float) -> None:
        """New target force of the present grasp (N)."""
        self._command(msgs.SetForce(_mN(force_N)))

    def send_visual_tokens(self, tokens_int8, scale: float, frame_id: int,
                           t_capture_us: int) -> None:
        """Wrist-camera tokens for the on-board force network (RETAF): ``tokens_int8`` is
        int8 [tokens][dim] (token-major, as ``tfg.nn.tokens.WristEncoder`` gives them),
        quantized with ``scale``; ``frame_id`` wraps at 16 bits; ``t_capture_us`` is the
        capture time on the device clock. Sent in chunks of CHUNK_BYTES, each acked."""
        import numpy as np

        tok = np.asarray(tokens_int8)
        if tok.ndim != 2 or not np.issubdtype(tok.dtype, np.integer) or \
                tok.min(initial=0) < -128 or tok.max(initial=0) > 127:
            raise ValueError(f"visual tokens must be int8 [tokens][dim] (got {tok.dtype} "
                             f"{list(tok.shape)})")
        data = tok.astype(np.int8).tobytes()
        n_chunks = max(1, -(-len(data) // msgs.CHUNK_BYTES))
        for i in range(n_chunks):
            self._command(msgs.VisualTokens(
                frame_id=int(frame_id) & 0xFFFF, chunk_index=i, n_chunks=n_chunks,
                frame_tokens=tok.shape[0], token_dim=tok.shape[1], scale=float(scale),
                t_capture_us=int(t_capture_us) & 0xFFFFFFFF,
                tokens=data[i * msgs.CHUNK_BYTES:(i + 1) * msgs.CHUNK_BYTES]))

    def release(self, width_mm: float = 0.0, speed: float = 0.0) -> None:
        """Let go and open to width_mm (0 = fully) at speed (mm/s; 0 = as fast as the fingers go:
        nothing is touched while opening)."""
        self._command(msgs.Open(_um(width_mm), _int(speed, "speed")))

    def stop(self, hold: bool = True) -> None:
        """Stop moving: hold the grip (never squeezing harder) or go limp."""
        self._command(msgs.Stop(msgs.StopMode.HOLD if hold else msgs.StopMode.LIMP))

    def ping(self, nonce: int = 0x5A5A) -> float:
        """Round trip; returns the device time the ping was decoded (s)."""
        r = self._request(msgs.Ping(nonce), msgs.Pong)
        if isinstance(r, msgs.Ack):  # a refusal (e.g. a session the device does not know)
            raise CommandRefused("ping", int(r.err), r.detail)
        if not isinstance(r, msgs.Pong):
            raise GripperError(f"ping: unexpected reply {r.SPEC.name} instead of a pong")
        return r.rx_t_us / 1e6

    def configure_telemetry(self, state_hz: float = 100.0, link_status_period_ms: int = 0,
                            tactile_decimation: int = 0) -> None:
        """State telemetry rate (Hz, 0 = off; rounded to a whole decimation of the control rate);
        tactile_decimation: a full tactile frame every N scans (0 = only requested ones)."""
        period_us = (self.info.control_period_us if self.info else 0) or 1000
        dec = 0 if state_hz <= 0 else max(1, round(1e6 / period_us / state_hz))
        cfg = msgs.TelemetryConfig(dec, _int(tactile_decimation, "tactile_decimation"),
                                   link_status_period_ms)
        self._command(cfg)
        self._telemetry_cfg = cfg  # restored after a reconnect

    def tactile_baseline(self, n_frames: int = 9) -> None:
        """Capture a new no-contact tactile baseline (median of n_frames scans). Refused
        (CommandRefused: TACT_NOT_AT_REST, TACT_BASELINE_FROZEN) while a pad is touched or
        a grasp holds."""
        self._command(msgs.TactileBaseline(_int(n_frames, "n_frames")))

    def request_tactile(self, n_frames: int = 1) -> None:
        """Ask for the next n_frames full tactile frames (see tactile_frames)."""
        self._command(msgs.TactileRequest(_int(n_frames, "n_frames")))

    def tactile_frames(self) -> list[TactileFrame]:
        """Full tactile frames received since the last call (tfg.tactile.TactileFrame: the
        firmware's processed counts, both pads)."""
        out, self._tactile_frames = self._tactile_frames, []
        return out

    def set_mode(self, mode: str | msgs.Mode) -> None:
        """Control mode: "force" (grasp/release/set_force), "position" (move_to) or "adaptive"
        (force mode with the on-board force network adapting the held force from tactile and
        send_visual_tokens; refused by a firmware without a working network). Only while
        IDLE; leaving position mode ends the move."""
        if isinstance(mode, str):
            try:
                mode = msgs.Mode[mode.strip().upper()]
            except KeyError:
                names = ", ".join(m.name.lower() for m in msgs.Mode)
                raise ValueError(f"unknown mode {mode!r} (one of: {names})") from None
        self._command(msgs.SetMode(int(mode)))

    def move_to(self, width_mm: float, speed_mm_s: float = 0.0, ceiling_N: float = 0.0) -> None:
        """Position mode: move to width_mm (mm) at speed_mm_s (mm/s, 0 = default), never
        pressing harder than ceiling_N (N, 0 = 45 N). Returns once started (wait_move tells how
        it ended). Refused outside POSITION mode."""
        if ceiling_N < 0:
            raise ValueError(f"ceiling must not be negative (got {ceiling_N:g} N)")
        self._events = [e for e in self._events if e.kind != msgs.EventKind.MOVE_DONE]
        self._command(msgs.MoveTo(_um(width_mm), _int(speed_mm_s, "speed"), _mN(ceiling_N)))

    def wait_move(self, timeout_s: float = 10.0) -> MoveResult:
        """Wait (transport clock) for the move started by move_to to end: arrived, or blocked
        (pressing at most its ceiling). LinkTimeout if it has not ended within timeout_s."""
        end = self.t.clock() + timeout_s
        while True:
            for i, e in enumerate(self._events):
                if e.kind == msgs.EventKind.MOVE_DONE:
                    del self._events[i]
                    force = self._latest.force_N if self._latest is not None else float("nan")
                    return MoveResult(e.code == Err.OK, e.value / 1000, force)
            left = end - self.t.clock()
            if left <= 0:
                raise LinkTimeout(f"move_to: the move did not end within {timeout_s:g} s")
            self.poll(min(left, 0.01))

    def clear_faults(self, faults: Fault | None = None) -> None:
        """Clear latched faults whose cause is gone (None: all); refused, naming those still
        present, if any of them is not gone."""
        mask = int(faults) if faults is not None else sum(int(f) for f in Fault)
        self._command(msgs.ClearFaults(mask))

    def reboot(self, bootloader: bool = False) -> None:
        """Open the grip, then restart the firmware (bootloader: into the ROM USB DFU
        bootloader, for `tfg flash --tool dfu-util`). The port goes away afterwards."""
        self._command(msgs.Bootloader() if bootloader else msgs.Reboot())

    # -- calibration ---------------------------------------------------------------------------
    def calib_get(self) -> tuple[bytes, int]:
        """The active calibration record (force_calib_encode bytes) and its calib_id (0: the
        firmware's datasheet default). Read in chunks, checked against the device's CRC-32."""
        data = bytearray()
        total, crc, calib_id = None, 0, 0
        while total is None or len(data) < total:
            off = len(data)
            r = self._request(msgs.CalibGet(off), msgs.CalibChunk)
            if isinstance(r, msgs.Ack):
                raise CommandRefused("calib_get", int(r.err), r.detail)
            if r.offset != off:
                continue  # a late answer to an earlier try
            if total is not None and (r.total_len, r.blob_crc32) != (total, crc):
                raise GripperError("calib_get: the calibration changed while it was read")
            total, crc, calib_id = r.total_len, r.blob_crc32, r.calib_id
            if not r.data and len(data) < total:
                raise GripperError(f"calib_get: device sent no data at offset {off} of {total}")
            data += bytes(r.data)
        if zlib.crc32(bytes(data)) != crc:
            raise GripperError("calib_get: CRC-32 of the record read does not match the device's")
        return bytes(data), calib_id

    def calib_put(self, record: bytes, calib_id: int) -> None:
        """Store a calibration record (force_calib_encode layout) on the device: chunks into
        its staging area, then a commit it checks (length, CRC-32, the record's own rules,
        calib_id equal to the record's) before storing. CommandRefused says why if not."""
        record = bytes(record)
        if not 1 <= len(record) <= 0xFFFF:
            raise ValueError(f"a calibration record is 1..65535 bytes (got {len(record)})")
        step = msgs.CHUNK_BYTES
        for off in range(0, len(record), step):
            self._command(msgs.CalibPut(len(record), off, record[off:off + step]))
        self._command(msgs.CalibCommit(len(record), zlib.crc32(record), calib_id & 0xFFFFFFFF))
        if self.info is not None:
            self.info = replace(self.info, calib_id=calib_id & 0xFFFFFFFF)

    def calib_drive(self, pwm_left: int, pwm_right: int) -> None:
        """Calibration only: raw PWM per finger (counts, closing positive, -300..300; the
        firmware clamps to the 45 N PWM). Refused unless IDLE (or already calibrating) in
        force mode. Send it again well within 1 s (the host watchdog) or the drive stops;
        ``stop()`` ends it."""
        pwm = (int(pwm_left), int(pwm_right))
        if any(not -300 <= p <= 300 for p in pwm):
            raise ValueError(f"calibration PWM is -300..300 counts per finger (got {pwm})")
        self._command(msgs.CalibDrive(pwm))

    def set_thermal_mode(self, mode: str | msgs.ThermalMode) -> None:
        """Thermal compensation of the force map: "none", "sensor" or "model" (the boot
        default). Not stored on the device."""
        if isinstance(mode, str):
            try:
                mode = msgs.ThermalMode[mode.strip().upper()]
            except KeyError:
                names = ", ".join(m.name.lower() for m in msgs.ThermalMode)
                raise ValueError(f"unknown thermal mode {mode!r} (one of: {names})") from None
        self._command(msgs.SetThermalMode(int(mode)))

    def set_leader_spring(self, stiffness_N_per_mm: float, rest_width_mm: float, *,
                          preload_N: float = 0.0, damping_N_per_mm_s: float = 0.0,
                          push_max_N: float = 10.0) -> None:
        """The spring the finger rings render in "teleop_leader" mode: preload plus stiffness
        times the squeeze past rest_width_mm, plus damping times the ring speed, pushing the
        operator's fingers at most push_max_N (10 N at most; the firmware enforces it too).
        Taken in any mode; not stored on the device."""
        top_N = msgs.LIMITS["teleop_push_max_mN"] / 1000
        if not 0.0 <= push_max_N <= top_N:
            raise ValueError(f"push_max_N is 0..{top_N:g} N (got {push_max_N})")
        self._command(msgs.SetLeaderSpring(
            stiffness_mN_per_mm=int(round(stiffness_N_per_mm * 1000)),
            preload_mN=int(round(preload_N * 1000)),
            rest_width_um=int(round(rest_width_mm * 1000)),
            damping_mN_per_mm_s=int(round(damping_N_per_mm_s * 1000)),
            push_max_mN=int(round(push_max_N * 1000))))

    # -- telemetry -----------------------------------------------------------------------------
    def poll(self, timeout_s: float = 0.0) -> None:
        """Read what arrived (waiting up to timeout_s); pings when the link has been quiet.
        With reconnect, a ping that gets no answer is ridden out (see _ride_out_silence)."""
        if self.t.clock() - self._last_tx >= KEEPALIVE_S:
            try:
                self.ping()
            except LinkTimeout:
                if not self.auto_reconnect:
                    raise
                self._ride_out_silence()
        self._pump(timeout_s)

    def wait(self, seconds: float) -> None:
        """Let seconds pass on the transport's clock, reading telemetry (and keeping alive)."""
        end = self.t.clock() + seconds
        while (left := end - self.t.clock()) > 0:
            self.poll(min(left, 0.01))

    def wait_still(self, timeout_s: float = 3.0, still_s: float = 0.3) -> GripperState:
        """Wait until both fingers have read no speed for still_s (s), at most timeout_s (s),
        and return the state then. A press that has just blocked still rings and creeps for
        about a second: its force estimate is worth reporting only once it is still."""
        end = self.t.clock() + timeout_s
        still_since = None
        while (now := self.t.clock()) < end:
            s = self.state()
            if any(v != 0.0 for v in s.finger_vel_mm_s):
                still_since = None
            elif still_since is None:
                still_since = now
            elif now - still_since >= still_s:
                return s
            self.poll(min(0.01, end - now))
        return self.state()

    def state(self) -> GripperState:
        """The latest state sample (waits for the first one)."""
        self.poll()
        end = self.t.clock() + 10 * self.reply_timeout_s
        while self._latest is None and self.t.clock() < end:
            self.poll(0.01)
        if self._latest is None:
            raise LinkTimeout("no state telemetry from the gripper (telemetry off?)")
        return self._latest

    def events(self) -> list[msgs.Event]:
        """Events received since the last call."""
        out, self._events = self._events, []
        return out

    def telemetry(self, duration_s: float | None = None) -> Iterator[GripperState]:
        """Yield each state sample as it arrives, for duration_s (None: forever)."""
        got: list[GripperState] = []
        unsubscribe = self.subscribe(got.append)
        try:
            end = None if duration_s is None else self.t.clock() + duration_s
            while end is None or self.t.clock() < end:
                self.poll(0.01)
                while got:
                    yield got.pop(0)
        finally:
            unsubscribe()

    def subscribe(self, callback: Callable[[GripperState], None]) -> Callable[[], None]:
        """Call callback(state) for every sample read from now on; returns an unsubscribe."""
        self._subscribers.append(callback)
        return lambda: self._subscribers.remove(callback)


def _serial_text(raw: bytes) -> str:
    """The unit serial as text: printable ASCII as is (the host port's "TFG-SIM-0001"),
    anything else (the STM32's binary 96-bit unique ID) as 24 hex digits."""
    text = raw.rstrip(b"\0")
    if text and all(0x20 < c < 0x7F for c in text):
        return text.decode("ascii")
    return raw.hex().upper()


def _int(v: float, what: str) -> int:
    if v < 0:
        raise ValueError(f"{what} must not be negative (got {v:g})")
    return int(round(v))


def _mN(force_N: float) -> int:
    return int(round(force_N * 1000))


def _um(mm: float) -> int:
    if mm < 0:
        raise ValueError(f"width must not be negative (got {mm:g} mm)")
    return int(round(mm * 1000))
