# SPDX-License-Identifier: Apache-2.0
"""Demonstrations for the RETAF force network from the simulator (no firmware needed).

Each trial samples one object of the paper's five tasks from its documented ranges
(``hil_sim.plant.catalog``), closes the plant's fingers on it open loop at a *base*
force (what a slow base policy commands: the expert's force times a log-normal error,
so some grasps are too weak and slip, some too hard and deform the object), lifts it
(or retreats from the vine), changes the base command once and may pull on the object
along the pads (a ramp to 0.8-1.5 x the friction the grip holds, so slip starts part way).
Every slipping instant of a trial is kept (up to half its samples), the rest drawn at
random. Every control instant (10 ms, the firmware's default 100 Hz) records:

- ``tactile_now`` / ``tactile_prev``: int16 [2][16][16], both pads now and 20 ms
  earlier, rendered by the tactile pad model (``hil_sim.tactile``) from the plant's
  contact patches (``GripperPlant.contact_for_tactile``, mapped as the lockstep rig
  maps them, ``hil_sim.tactile.plant_feed``) as the firmware's processed frame would
  hold them: each
  taxel alone on its row (what crosstalk compensation recovers), minus the unloaded
  reading (the baseline), plus ADC noise;
- ``image``: float32 [3][32][32] in [0, 1], a wrist view drawn from the object's kind,
  size, ripeness or liquid level and pose (slip moves it down the image), with the
  fingers at the jaw width (:func:`render_wrist_view`);
- ``proprio``: int32 (width_um, force_mN, velocity_um_s): jaw width, the base command,
  closing speed over 20 ms (positive = closing), with sensor-like noise;
- ``force_N``: the label, what an expert would command now (:func:`expert_force_N`).

Labelling rule (the expert sees the plant's true state):

1. start from the middle of the task's force window;
2. raise it to ``hold_margin`` (1.3) x the squeeze that friction needs against the
   load the expert anticipates, ``load / (2 mu_s)`` (weight, lift, stem tension), and,
   once the object slides (slip within the last 20 ms), to ``slip_margin`` (1.5) x the
   squeeze for the whole load including an outside pull;
3. cap it at the squeeze that deforms the object to ``deform_share`` (70 %) of its
   deformation limit (or of its break strain) and at ``break_share`` (80 %) of its
   break force: a soft or ripe object is held gently, and the label drops when the
   object is being squeezed toward its limit;
4. clip to [0.45 N (the gripper's floor), window top].

Trials stop when the object breaks or drops. 4000 samples (~180 trials) take about 45 s
with ``workers=2`` on an idle 2-core machine (trials spread over processes; the result
does not depend on the worker count).
"""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, fields, replace

import numpy as np

from hil_sim.plant import GripperPlant, sample_object
from hil_sim.plant.scripted import close_to_force, pwm_for_force, set_pwm
from hil_sim.tactile import network
from hil_sim.tactile.contact import Contact, pressure_map
from hil_sim.tactile.pad import TactilePad
from hil_sim.tactile.params import PadParams
from hil_sim.tactile.plant_feed import pad_contact_to_tactile

TASKS = ("tofu", "chip", "cherry_tomato", "dropper", "vine_tomato")
"""The paper's five tasks, in label order (the same as tfg.nn.synthetic.TASKS)."""
KIND_OF_TASK = {"tofu": "tofu", "chip": "chip", "cherry_tomato": "tomato",
                "dropper": "dropper", "vine_tomato": "vine_tomato"}
"""Plant object kind of each task."""
CONTROL_PERIOD_S = 0.01
"""One sample instant per 10 ms (the firmware's default network rate)."""
HISTORY_STEPS = 2
"""tactile_prev is this many control periods (20 ms) before tactile_now."""
IMAGE_SIZE = 32
_PX_PER_MM = 0.5  # wrist camera: the 32 px image spans ~64 mm at the fingertips


@dataclass(frozen=True)
class DemoConfig:
    """How trials are scripted and labelled (see the module docstring)."""

    hold_s: float = 1.2
    samples_per_trial: int = 24
    gap_m: float = 2e-3
    command_spread: float = 0.35
    lift_accel_m_s2: tuple[float, float] = (0.5, 3.0)
    retreat_m_s: tuple[float, float] = (0.01, 0.05)
    pull_prob: float = 0.7
    pull_share: tuple[float, float] = (0.8, 1.5)
    width_noise_um: float = 100.0
    velocity_noise_um_s: float = 300.0
    noise_counts: float = 2.0
    hold_margin: float = 1.3
    slip_margin: float = 1.5
    deform_share: float = 0.7
    break_share: float = 0.8
    floor_N: float = 0.45


@dataclass(frozen=True)
class DemoBatch:
    """Arrays of a data set (first axis = sample); the names of tfg.nn.synthetic's batch."""

    task: np.ndarray  # int64 [n], index into TASKS
    tactile_now: np.ndarray  # int16 [n][2][16][16], counts (baseline subtracted)
    tactile_prev: np.ndarray  # int16 [n][2][16][16], 20 ms earlier
    image: np.ndarray  # float32 [n][3][32][32], 0..1
    proprio: np.ndarray  # int32 [n][3]: width_um, force_mN, velocity_um_s
    force_N: np.ndarray  # float32 [n], the expert's target force
    slip: np.ndarray  # bool [n], the object slid between the two frames
    trial: np.ndarray  # int64 [n], which trial (for splits by object)

    def __len__(self) -> int:
        return int(self.task.shape[0])

    def subset(self, index: np.ndarray | slice) -> DemoBatch:
        """Rows ``index`` of every array."""
        return DemoBatch(*(getattr(self, f.name)[index] for f in fields(self)))


# ---- labelling ----

def safe_force_N(plant: GripperPlant, cfg: DemoConfig) -> float:
    """Largest squeeze the expert allows: deformation and break limits with margins (N)."""
    body = plant.body
    o = body.p
    caps = [math.inf]
    for frac in (o.deform_limit_frac, o.break_deform_frac):
        if math.isfinite(frac):
            caps.append(body.elastic(cfg.deform_share * frac * o.width_m)[0])
    if math.isfinite(o.break_force_N):
        caps.append(cfg.break_share * o.break_force_N)
    return min(caps)


def expert_force_N(plant: GripperPlant, cfg: DemoConfig, slipping: bool) -> float:
    """The demonstrated target force for the plant's present state (N); slipping: the
    object slid within the last 20 ms."""
    body = plant.body
    o = body.p
    lo, hi = o.force_window_N
    force = 0.5 * (lo + hi)
    load = body.tangential_load_N(plant.params.gravity_m_s2)
    # Weight, lift and stem tension are anticipated; an outside pull only once it slips.
    expected = load - body.pull_N
    force = max(force, cfg.hold_margin * expected / (2.0 * o.mu_static))
    if slipping:
        force = max(force, cfg.slip_margin * load / (2.0 * o.mu_static))
    force = min(force, safe_force_N(plant, cfg))
    return float(np.clip(force, cfg.floor_N, hi))


# ---- tactile ----

def processed_frame(pad: TactilePad, contact: Contact | None, t_s: float,
                    rng: np.random.Generator, noise_counts: float) -> np.ndarray:
    """One pad as the firmware's processed frame holds it (int16 [16][16], counts)."""
    p = pad.p
    g = pad.conductance(pressure_map(contact, p), t_s)  # advances the film (hysteresis)
    rest = pad.conductance(np.zeros((p.rows, p.cols)), t_s, advance=False)
    fs = p.full_scale_counts
    counts = network.isolated(g, fs) - network.isolated(rest, fs)
    counts = counts + rng.normal(0.0, noise_counts, counts.shape)
    return np.clip(np.rint(counts), -fs, fs).astype(np.int16)


# ---- wrist view ----

def render_wrist_view(rng: np.random.Generator, plant: GripperPlant) -> np.ndarray:
    """3x32x32 wrist image of the grasped object in [0, 1] (kind, size, state, pose)."""
    body = plant.body
    o = body.p
    yy, xx = np.mgrid[0:IMAGE_SIZE, 0:IMAGE_SIZE].astype(np.float64)
    img = np.full((3, IMAGE_SIZE, IMAGE_SIZE), 0.45 + rng.uniform(-0.08, 0.08))
    cx = 16.0 + rng.normal(0.0, 1.0)
    cy = 16.0 + rng.normal(0.0, 1.0) + body.slip_m * 1e3 * _PX_PER_MM
    rx = max(0.5 * (o.width_m - body.deformation_m) * 1e3 * _PX_PER_MM, 1.0)
    ry = max(0.5 * o.height_m * 1e3 * _PX_PER_MM, 1.0)
    if o.kind == "tofu":
        mask = (np.abs(yy - cy) < ry) & (np.abs(xx - cx) < rx)
        colour = (0.93, 0.91, 0.80)
    elif o.kind == "chip":
        mask = ((yy - cy) / ry) ** 2 + ((xx - cx) / rx) ** 2 < 1.0
        colour = (0.90, 0.72, 0.25) if o.side_up == "dome_up" else (0.80, 0.60, 0.20)
    elif o.kind == "dropper":
        mask = (np.abs(yy - cy) < ry) & (np.abs(xx - cx) < rx)
        colour = (0.60, 0.25, 0.20)  # rubber bulb
    else:
        mask = (yy - cy) ** 2 + (xx - cx) ** 2 < rx * ry
        ripe = o.ripeness if o.ripeness is not None else 0.5
        colour = tuple((1.0 - ripe) * np.array([0.35, 0.70, 0.20])
                       + ripe * np.array([0.85, 0.12, 0.10]))
    for ch in range(3):
        img[ch][mask] = colour[ch]
    if body.dropper is not None:  # glass tube below the bulb, liquid up to its level
        tube = (np.abs(xx - cx) < 1.5) & (yy > cy + ry) & (yy < cy + ry + 10)
        img[:, tube] = 0.85
        fill = body.dropper.liquid_m3 / o.dropper.bulb_volume_m3
        liquid = mask & (yy > cy + ry - 2.0 * ry * fill)
        img[0][liquid], img[1][liquid], img[2][liquid] = 0.15, 0.25, 0.60
    if o.vine is not None and body.attached:  # green stem above the fruit
        stem = (np.abs(xx - cx) < 1.0) & (yy < cy - ry + 1) & (yy > cy - ry - 8)
        img[0][stem], img[1][stem], img[2][stem] = 0.20, 0.55, 0.15
    half_jaw = 0.5 * plant.jaw_width_m * 1e3 * _PX_PER_MM
    for edge in (cx - half_jaw, cx + half_jaw):  # the two fingers' pads
        finger = (np.abs(xx - edge) < 1.5) & (np.abs(yy - 16.0) < 9)
        img[:, finger] = 0.1
    img = img * rng.uniform(0.85, 1.15) + rng.normal(0.0, 0.03, img.shape)
    return np.clip(img, 0.0, 1.0).astype(np.float32)


# ---- trials ----

def _base_command_N(rng: np.random.Generator, plant: GripperPlant, cfg: DemoConfig) -> float:
    """What the base policy commands: the expert's resting force with a log-normal error."""
    lo, hi = plant.body.p.force_window_N
    body = plant.body
    rest = float(np.clip(min(0.5 * (lo + hi), safe_force_N(plant, cfg)), cfg.floor_N, hi))
    if body.p.vine is not None:  # the stem will pull: the base policy knows some of it
        rest = min(hi, rest * 1.2)
    c = rest * math.exp(rng.normal(0.0, cfg.command_spread))
    return float(np.clip(c, cfg.floor_N, min(1.5 * hi, 12.0)))


def _trial(seed: int, index: int, cfg: DemoConfig) -> dict[str, list]:
    """One scripted grasp; its sampled instants as lists of arrays."""
    rng = np.random.default_rng([seed, index])
    task_ix = index % len(TASKS)
    obj = sample_object(KIND_OF_TASK[TASKS[task_ix]], rng)
    if obj.dropper is not None:  # some liquid drawn up already: mass and image vary
        fill = rng.uniform(0.0, 0.7) * obj.dropper.bulb_volume_m3
        obj = obj.with_(dropper=replace(obj.dropper, initial_liquid_m3=fill))
    plant = GripperPlant.build(obj, jaw_width_m=min(obj.width_m + 2.0 * cfg.gap_m,
                                                    0.095))
    pad_params = PadParams(drift=False, spike_prob=0.0)
    pads = [TactilePad(pad_params, seed=int(rng.integers(1 << 30))) for _ in range(2)]
    command = _base_command_N(rng, plant, cfg)
    close_to_force(plant, command, settle_s=0.1)
    steps = int(round(cfg.hold_s / CONTROL_PERIOD_S))
    lift_end = int(rng.integers(20, 40))
    change_at = int(rng.integers(40, 90))
    pull_on = int(rng.integers(15, max(16, steps - 40))) if rng.random() < cfg.pull_prob else -1
    pull_off = pull_on + int(rng.integers(10, 30))
    pull_top = rng.uniform(*cfg.pull_share) * 2.0 * obj.mu_static
    if obj.vine is not None:
        plant.set_retreat(rng.uniform(*cfg.retreat_m_s))
    else:
        plant.set_lift(rng.uniform(*cfg.lift_accel_m_s2))
    frames: list[np.ndarray] = []
    widths: list[float] = []
    slips: list[float] = []
    rec: dict[str, list] = {k: [] for k in ("tactile_now", "tactile_prev", "image", "proprio",
                                            "force_N", "slip")}
    step_ns = int(CONTROL_PERIOD_S * 1e9)
    for k in range(steps):
        if k == lift_end and obj.vine is None:
            plant.set_lift(0.0)
        if k == change_at:
            command = _base_command_N(rng, plant, cfg)
            set_pwm(plant, pwm_for_force(command, plant.params))
        if pull_on <= k < pull_off:  # a pull ramping up: slip starts part way, slowly
            share = pull_top * (k - pull_on + 1) / (pull_off - pull_on)
            plant.set_pull(share * max(plant.squeeze_force_N, 0.1))
        if k == pull_off:
            plant.set_pull(0.0)
        plant.advance_to(plant.now_ns + step_ns)
        body = plant.body
        if not body.present or body.broken:
            break
        t_s = plant.now_ns * 1e-9
        contact = plant.contact_for_tactile()
        frames.append(np.stack([
            processed_frame(pad, pad_contact_to_tactile(pc, pad_params), t_s, rng,
                            cfg.noise_counts)
            for pad, pc in zip(pads, contact.pads, strict=True)]))
        widths.append(plant.jaw_width_m)
        slips.append(body.slip_m)
        if k < HISTORY_STEPS or not all(pc.in_contact for pc in contact.pads):
            continue
        rec["tactile_now"].append(frames[-1])
        rec["tactile_prev"].append(frames[-1 - HISTORY_STEPS])
        rec["image"].append(render_wrist_view(rng, plant))
        dt_s = HISTORY_STEPS * CONTROL_PERIOD_S
        closing_um_s = (widths[-1 - HISTORY_STEPS] - widths[-1]) / dt_s * 1e6
        rec["proprio"].append((
            round(widths[-1] * 1e6 + rng.normal(0.0, cfg.width_noise_um)),
            round(command * 1000.0),
            round(closing_um_s + rng.normal(0.0, cfg.velocity_noise_um_s))))
        slipping = body.sliding or slips[-1] - slips[-1 - HISTORY_STEPS] > 1e-4
        rec["force_N"].append(expert_force_N(plant, cfg, slipping))
        rec["slip"].append(slipping)
    # Slip instants are few and short (a slide ends in a drop within tens of ms): keep them
    # all (up to half the trial's share), then fill with instants drawn at random.
    slip_ix = np.flatnonzero(rec["slip"])[: cfg.samples_per_trial // 2]
    rest = np.setdiff1d(np.arange(len(rec["force_N"])), slip_ix)
    fill = min(cfg.samples_per_trial - len(slip_ix), len(rest))
    drawn = rng.choice(rest, fill, replace=False) if fill else np.zeros(0, np.int64)
    pick = np.sort(np.concatenate([slip_ix, drawn]).astype(np.int64))
    keep = len(pick)
    out = {name: [values[i] for i in pick] for name, values in rec.items()}
    out["task"] = [task_ix] * keep
    out["trial"] = [index] * keep
    return out


def _trials(args: tuple[int, list[int], DemoConfig]) -> list[dict[str, list]]:
    seed, indices, cfg = args
    return [_trial(seed, i, cfg) for i in indices]


def generate(n: int, seed: int = 0, cfg: DemoConfig | None = None,
             workers: int = 1, on_samples=None) -> DemoBatch:
    """``n`` demonstration instants from consecutive trials, deterministic for ``seed``.

    Trial i grasps a fresh object of task ``TASKS[i % 5]``; the same seed gives the same
    data whatever ``workers`` (processes) is. on_samples(count), if given, is told how many
    of the n instants are ready as each trial finishes (a progress display)."""
    if n < 1:
        raise ValueError(f"sample count must be >= 1 (got {n})")
    if workers < 1:
        raise ValueError(f"workers must be >= 1 (got {workers})")
    cfg = cfg or DemoConfig()
    parts: list[dict[str, list]] = []
    have, next_trial = 0, 0
    pool = ProcessPoolExecutor(workers) if workers > 1 else None
    try:
        while have < n:
            # A round of trials sized for what is missing (+10 % for early drops).
            count = max(workers, math.ceil(1.1 * (n - have) / cfg.samples_per_trial))
            idx = list(range(next_trial, next_trial + count))
            next_trial += count
            # One job per trial, results in order: each finished trial can be counted.
            jobs = [(seed, [i], cfg) for i in idx]
            chunk = max(1, len(jobs) // (4 * workers))
            results = pool.map(_trials, jobs, chunksize=chunk) if pool else map(_trials, jobs)
            for (trial,) in results:
                if trial["trial"]:
                    parts.append(trial)
                    have += len(trial["trial"])
                if on_samples is not None:
                    on_samples(min(have, n))
    finally:
        if pool:
            pool.shutdown()

    def cat(name: str, dtype: type) -> np.ndarray:
        return np.asarray([v for p in parts for v in p[name]], dtype)[:n]

    return DemoBatch(task=cat("task", np.int64), tactile_now=cat("tactile_now", np.int16),
                     tactile_prev=cat("tactile_prev", np.int16), image=cat("image", np.float32),
                     proprio=cat("proprio", np.int32), force_N=cat("force_N", np.float32),
                     slip=cat("slip", bool), trial=cat("trial", np.int64))
