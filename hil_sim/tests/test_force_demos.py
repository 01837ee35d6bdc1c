# SPDX-License-Identifier: Apache-2.0
"""hil_sim.datasets.force_demos: simulator demonstrations for the RETAF force network."""

from __future__ import annotations

import numpy as np
import pytest

from hil_sim.datasets import force_demos as fd
from hil_sim.plant import GripperPlant, sample_object

SMALL = fd.DemoConfig(hold_s=0.4, samples_per_trial=6)


def test_same_seed_same_data_whatever_the_worker_count():
    a = fd.generate(24, seed=3, cfg=SMALL)
    b = fd.generate(24, seed=3, cfg=SMALL, workers=2)
    for name in ("task", "tactile_now", "tactile_prev", "image", "proprio", "force_N", "trial"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    c = fd.generate(24, seed=4, cfg=SMALL)
    assert not np.array_equal(a.force_N, c.force_N)


def test_samples_have_the_network_input_shapes_and_every_task():
    d = fd.generate(30, seed=1, cfg=SMALL)
    assert len(d) == 30
    assert d.tactile_now.shape == (30, 2, 16, 16) and d.tactile_now.dtype == np.int16
    assert d.image.shape == (30, 3, 32, 32) and 0.0 <= d.image.min() <= d.image.max() <= 1.0
    assert d.proprio.shape == (30, 3) and d.proprio.dtype == np.int32
    assert set(d.task.tolist()) == set(range(len(fd.TASKS)))
    # Both pads touch the object: pressure on each, and the frames 20 ms apart differ.
    assert (d.tactile_now.reshape(30, 2, -1).max(axis=2) > 20).all()
    assert np.any(d.tactile_now != d.tactile_prev)


def test_labels_stay_inside_each_task_window():
    d = fd.generate(40, seed=2, cfg=SMALL)
    for k, task in enumerate(fd.TASKS):
        kind = fd.KIND_OF_TASK[task]
        hi = sample_object(kind, 0).force_window_N[1]
        labels = d.force_N[d.task == k]
        assert labels.min() >= SMALL.floor_N and labels.max() <= hi + 1e-6, task


def _plant(obj) -> GripperPlant:
    return GripperPlant.build(obj, jaw_width_m=obj.width_m + 4e-3)


def test_expert_raises_the_force_when_the_object_slips_under_a_pull():
    obj = sample_object("tofu", 5)
    plant = _plant(obj)
    plant.set_pull(3.0 * obj.window_mid_N * obj.mu_static)
    rested = fd.expert_force_N(plant, fd.DemoConfig(), slipping=False)
    slipping = fd.expert_force_N(plant, fd.DemoConfig(), slipping=True)
    assert rested == pytest.approx(min(obj.window_mid_N, fd.safe_force_N(plant, fd.DemoConfig())))
    assert slipping > rested


def test_expert_holds_a_ripe_tomato_below_its_window_middle():
    from hil_sim.plant.catalog import sample_tomato

    rng = np.random.default_rng(0)
    ripe, firm = _plant(sample_tomato(rng, ripeness=1.0)), _plant(sample_tomato(rng, ripeness=0.0))
    cfg = fd.DemoConfig()
    assert fd.expert_force_N(ripe, cfg, False) < ripe.body.p.window_mid_N
    assert fd.expert_force_N(firm, cfg, False) == pytest.approx(firm.body.p.window_mid_N)


def test_bad_counts_are_refused():
    with pytest.raises(ValueError, match="sample count"):
        fd.generate(0)
    with pytest.raises(ValueError, match="workers"):
        fd.generate(4, workers=0)
