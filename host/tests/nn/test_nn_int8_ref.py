# SPDX-License-Identifier: Apache-2.0
"""The Python integer reference against hand-worked values and plain-integer models."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from tfg.nn import int8_ref as ref

M_HALF = 1 << 30
M_MAX = (1 << 31) - 1


def _round_half_up(q: Fraction) -> int:
    return math.floor(q + Fraction(1, 2))


def _round_half_away(q: Fraction) -> int:
    return math.floor(q + Fraction(1, 2)) if q >= 0 else -math.floor(-q + Fraction(1, 2))


def requantize_model(acc: int, m: int, shift: int) -> int:
    """The requantization rule (nn_fixed.h) with exact fractions: a second, independent form."""
    x = max(min(acc * 2 ** max(shift, 0), ref.INT32_MAX), ref.INT32_MIN)
    h = _round_half_up(Fraction(x * m, 2**31))
    return _round_half_away(Fraction(h, 2 ** max(-shift, 0)))


@pytest.mark.parametrize("real, want", [
    (0.0, (0, 0)), (0.5, (M_HALF, 0)), (1.0, (M_HALF, 1)), (0.75, (3 << 29, 0)),
    (1.0 - 2.0**-33, (M_HALF, 1)),          # rounds up to 2^31: halved, shift + 1
    (2.0**-40, (0, 0)),                       # shift below -31 flushes to zero
    (2.0**-32, (M_HALF, -31)),
])
def test_quantize_multiplier_corners(real: float, want: tuple[int, int]) -> None:
    assert ref.quantize_multiplier(real) == want


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf"), 2.0**40])
def test_quantize_multiplier_refuses_what_cannot_be_encoded(bad: float) -> None:
    with pytest.raises(ValueError):
        ref.quantize_multiplier(bad)


def test_quantize_multiplier_round_trips_within_half_a_unit() -> None:
    rng = np.random.default_rng(1)
    for real in 10.0 ** rng.uniform(-9, 1, size=500):
        m, s = ref.quantize_multiplier(real)
        assert M_HALF <= m <= M_MAX
        assert abs(m * 2.0 ** (s - 31) - real) <= 2.0 ** (s - 32)


def test_requantize_double_rounding_ties() -> None:
    got = ref.requantize([1, 2, 3, -1, -2, -3, 5, -5], M_HALF, -1)
    assert got.tolist() == [1, 1, 1, 0, -1, -1, 2, -1]


def test_requantize_matches_the_exact_fraction_model() -> None:
    rng = np.random.default_rng(2)
    accs = np.concatenate([rng.integers(-200, 201, 300),
                           rng.integers(ref.INT32_MIN, ref.INT32_MAX, 300, endpoint=True),
                           [ref.INT32_MIN, ref.INT32_MAX, 0, -1, 1]])
    for m in (0, M_HALF, M_MAX, 1_500_000_000, 1_234_567_891):
        for shift in (-31, -20, -7, -1, 0, 1, 5, 31):
            got = ref.requantize(accs, m, shift)
            want = [requantize_model(int(a), m, shift) for a in accs]
            assert got.tolist() == want, (m, shift)


def test_requantize_per_channel_broadcasts_on_the_last_axis() -> None:
    acc = np.array([[100, 100], [-100, -100]])
    got = ref.requantize(acc, [M_HALF, M_HALF], [1, 0])  # x1 and x0.5
    assert got.tolist() == [[100, 50], [-100, -50]]


def test_fully_connected_hand_worked() -> None:
    y = ref.fully_connected([[1, 2, 3]], 1, [[1, 1, 1], [2, -1, 0]], [10, -3], 5,
                            [M_HALF, M_HALF], [1, 1], -128, 127)
    assert y.tolist() == [[18, 1]]
    stats: dict[str, int] = {}
    relu = ref.fully_connected([[1, 2, 3]], 1, [[1, 1, 1], [2, -1, 0]], [10, -3], 5,
                               [M_HALF, M_HALF], [1, 1], 5, 127, stats=stats)
    assert relu.tolist() == [[18, 5]]
    assert stats == {"sat_hi": 0, "sat_lo": 0}


def test_saturation_is_counted_above_and_below_int8() -> None:
    stats: dict[str, int] = {}
    y = ref.fully_connected([[0]], 0, [[0], [0], [0]], [1000, -1000, 5], 0, [M_HALF] * 3,
                            [1] * 3, -128, 127, stats=stats)
    assert y.tolist() == [[127, -128, 5]]
    assert stats == {"sat_hi": 1, "sat_lo": 1}


def _conv_naive(x, zp, w, bias, stride, pad):
    c, h, wd = x.shape
    o, _, kh, kw = w.shape
    oh = (h + 2 * pad[0] - kh) // stride[0] + 1
    ow = (wd + 2 * pad[1] - kw) // stride[1] + 1
    acc = np.zeros((o, oh, ow), np.int64)
    for oc in range(o):
        for oy in range(oh):
            for ox in range(ow):
                s = int(bias[oc])
                for ci in range(c):
                    for ky in range(kh):
                        for kx in range(kw):
                            iy, ix = oy * stride[0] - pad[0] + ky, ox * stride[1] - pad[1] + kx
                            v = int(x[ci, iy, ix]) if 0 <= iy < h and 0 <= ix < wd else zp
                            s += (v - zp) * int(w[oc, ci, ky, kx])
                acc[oc, oy, ox] = s
    return acc


def test_conv2d_pads_with_the_zero_point_like_a_naive_loop() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        c, h, wd, o = (int(v) for v in rng.integers(1, [4, 7, 7, 4]))
        kh, kw = (int(v) for v in rng.integers(1, 4, size=2))
        stride = tuple(int(v) for v in rng.integers(1, 3, size=2))
        pad = tuple(int(v) for v in rng.integers(0, 3, size=2))
        if (h + 2 * pad[0] < kh) or (wd + 2 * pad[1] < kw):
            continue
        x = rng.integers(-128, 128, (c, h, wd))
        w = rng.integers(-127, 128, (o, c, kh, kw))
        bias = rng.integers(-1000, 1000, o)
        zp = int(rng.integers(-128, 128))
        want = np.clip(_conv_naive(x, zp, w, bias, stride, pad), -128, 127)
        got = ref.conv2d(x, zp, w, bias, 0, [M_HALF] * o, [1] * o, stride, pad)
        assert got.tolist() == want.tolist()


def test_conv2d_hand_worked_box_filter() -> None:
    x = np.arange(1, 10).reshape(1, 3, 3)
    got = ref.conv2d(x, 0, np.ones((1, 1, 3, 3), int), None, 0, [M_HALF], [1], padding=(1, 1))
    assert got[0].tolist() == [[12, 21, 16], [27, 45, 33], [24, 39, 28]]


def test_batch_matmul_hand_worked() -> None:
    got = ref.batch_matmul([[[3, -1]]], [[[1, 2], [0, -3]]], 1, -1, 0, M_HALF, 1, -128, 127)
    assert got.tolist() == [[[-2, 6]]]


def test_softmax_params_of_a_common_scale() -> None:
    assert ref.softmax_params(1.0, 0.1) == (1717986918, 23, -248)
    with pytest.raises(ValueError):
        ref.softmax_params(1.0, 1e-9)
    with pytest.raises(ValueError):
        ref.softmax_params(1.0, 0.1, integer_bits=4)


def test_softmax_table_gives_identical_results_to_the_fixed_point_exp() -> None:
    rng = np.random.default_rng(4)
    for _ in range(300):
        m = int(rng.integers(M_HALF, M_MAX, endpoint=True))
        ls = int(rng.integers(0, 32))
        dmin = -ref.softmax_input_radius(ls)
        if rng.integers(3) == 0:
            dmin = -int(rng.integers(0, -dmin + 1))
        x = rng.integers(-128, 128, (int(rng.integers(1, 5)), int(rng.integers(1, 80))))
        table = ref.softmax_exp_table(m, ls)
        assert np.array_equal(ref.softmax_with_table(x, table, dmin),
                              ref.softmax(x, m, ls, dmin))


def test_softmax_table_entries_are_the_exp_of_each_rescaled_diff() -> None:
    m, ls, dmin = ref.softmax_params(1.0, 0.1)
    table = ref.softmax_exp_table(m, ls)
    assert table[255] == ref.INT32_MAX
    assert (table[: 255 + dmin] == 0).all()
    diffs = np.arange(dmin, 1)
    exact = np.exp(diffs * 0.1) * 2.0**31
    assert np.max(np.abs(table[diffs + 255] - exact)) < 2e-6 * 2.0**31


def test_softmax_is_within_one_step_of_the_float_softmax() -> None:
    rng = np.random.default_rng(5)
    for scale in (0.02, 0.1, 0.3):
        m, ls, dmin = ref.softmax_params(1.0, scale)
        x = rng.integers(-128, 128, (40, 17))
        p = np.exp((x - x.max(1, keepdims=True)) * scale)
        p /= p.sum(1, keepdims=True)
        want = np.clip(np.round(p * 256) - 128, -128, 127)
        assert np.max(np.abs(ref.softmax(x, m, ls, dmin).astype(int) - want)) <= 1


def test_softmax_known_rows() -> None:
    m, ls, dmin = ref.softmax_params(1.0, 0.1)
    assert ref.softmax([[5]], m, ls, dmin).tolist() == [[127]]
    assert ref.softmax([[5, 5]], m, ls, dmin).tolist() == [[0, 0]]
    assert ref.softmax([[10, 0, -100]], m, ls, dmin).tolist() == [[59, -59, -128]]


def test_exp_on_its_interval_is_the_taylor_series_within_its_remainder() -> None:
    # The polynomial sees only 2^24 distinct inputs (Q0.31 in [-1/4, 0), steps of 32): a
    # dense sweep. Four terms around -1/8 leave at most (1/8)^5 / 5! of exp(0), which is
    # 546 steps of Q0.31, plus a few of rounding; the int32 guards inside raise on overflow.
    a = np.arange(-(1 << 24), 0, 97, dtype=np.int64) * 32
    out = ref._exp_on_interval_neg_quarter_to_0(a)
    exact = np.exp(a / 2.0**31) * 2.0**31
    assert np.max(np.abs(out - exact)) <= 2.0**31 * 0.125**5 / 120 + 8
    assert np.all(np.diff(out) >= 0)  # exp rises: no step of the sweep may fall


def test_add_matches_real_arithmetic() -> None:
    p = ref.add_params(0.1, 0.2, 0.3)
    got = ref.add([10, -50, 127, -128], 3, [20, 7, 127, -128], -5, p["a_multiplier"],
                  p["a_shift"], p["b_multiplier"], p["b_shift"], 2, p["out_multiplier"],
                  p["out_shift"])
    a = (np.array([10, -50, 127, -128]) - 3) * 0.1
    b = (np.array([20, 7, 127, -128]) + 5) * 0.2
    want = np.clip(np.round((a + b) / 0.3) + 2, -128, 127)
    assert np.max(np.abs(got.astype(int) - want)) <= 1
    assert got.tolist() == [21, -8, 127, -124]


def test_clamp_count_clamps_and_counts() -> None:
    v, n = ref.clamp_count([-300, -128, 0, 127, 128, 1000], -128, 127)
    assert v.tolist() == [-128, -128, 0, 127, 127, 127]
    assert n == 3


@pytest.mark.parametrize("call", [
    lambda: ref.fully_connected([[1.5]], 0, [[1]], [0], 0, [M_HALF], [1], -128, 127),
    lambda: ref.fully_connected([[1]], 0, [[1, 2]], [0], 0, [M_HALF], [1], -128, 127),
    lambda: ref.fully_connected([[200]], 0, [[1]], [0], 0, [M_HALF], [1], -128, 127),
    lambda: ref.requantize([1], M_HALF, 32),
    lambda: ref.softmax([[1]], M_HALF, 23, -1000),
    lambda: ref.softmax(np.zeros((1, 512), int), M_HALF, 23, -248),
    lambda: ref.add([1], 0, [1], 0, M_HALF, 0, M_HALF, 0, 0, M_HALF, 0, left_shift=24),
])
def test_out_of_spec_arguments_raise_value_error(call) -> None:
    with pytest.raises(ValueError):
        call()
