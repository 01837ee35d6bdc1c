# SPDX-License-Identifier: Apache-2.0
"""The RETAF force adaptation network (float, PyTorch) and its MAC budget.

Two parts with one training graph:

- host side, :class:`~tfg.nn.visual_encoder.VisualEncoder`: wrist image [3][32][32] ->
  K visual tokens [D][K], run at camera rate (30 Hz) and streamed to the gripper as int8;
- MCU side, :class:`ForceNet` minus the encoder: tactile tokenizer (two 2x2 stride-2
  convolutions over 4 channels: both pads now and their change over ``history_ms``),
  one joint-attention layer over the 16 tactile + K visual tokens, proprioception
  embedding, and an MLP head giving the target grip force in newtons.

Only ops with an int8 reference are used (conv2d, fully connected, batch matmul,
softmax, add, ReLU), so the quantized network is integer-only and bit-exact with C.

Joint attention with a single learned query ("query", the default): the score of token
x_i is q . (W_k x_i + b_k) / sqrt(D); the key bias adds the same constant to every score
and cancels in the softmax, so the query and key projection fold exactly into one score
vector per modality (a 1x1 convolution with one output channel). Because the attention
weights sum to one, the value projection folds into the output projection the same way:
out = W_o W_v (sum_i a_i x_i) + const. The folded form is what is trained and shipped;
it costs ~1.2k MACs against ~36k for full self-attention over the same tokens
(:func:`mac_count`), and the network's single scalar output needs only one query.
"full" (multi-token self-attention, then mean pooling) is kept, float only, for
comparison; it has no int8 export. Measured on the synthetic stand-in (4,000 samples,
30 epochs, seed 0) with the earlier 3x3/2 tokenizer: held-out float RMSE 0.28 N with
the single query (39k MACs, a 20-element softmax) vs 0.21 N with full attention (72k
MACs, 400 softmax elements); below the gripper's ~0.2 N force resolution the
difference does not pay for twice the MCU time. The shipped 2x2/2 tokenizer with the
single query: 0.19 N at 19k MACs.

Tensor layouts follow the C executor: channels first, tokens as [D][N] (a conv output
[D][4][4] is directly 16 tactile tokens).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

import torch
from torch import nn

from tfg.link.messages import HARD_CEILING_mN
from tfg.nn.visual_encoder import VisualEncoder

PROPRIO_NAMES = ("width_um", "force_mN", "velocity_um_s")
"""Proprioception inputs, in firmware integer units."""


@dataclass(frozen=True)
class Normalisation:
    """Input and output statistics; raw inputs are integers in firmware units.

    Tactile channel c (pad0 now, pad1 now, pad0 change, pad1 change) in counts is fed as
    (raw - offset[c]) / std[c]; proprio likewise; the force label as (f - mean) / std.
    Offsets are integers so the MCU subtracts them exactly.
    """

    tactile_offset: tuple[int, ...] = (0, 0, 0, 0)
    tactile_std: tuple[float, ...] = (500.0, 500.0, 300.0, 300.0)
    proprio_offset: tuple[int, ...] = (0, 0, 0)
    proprio_std: tuple[float, ...] = (10000.0, 2000.0, 5000.0)
    force_mean_N: float = 3.0
    force_std_N: float = 1.5


@dataclass(frozen=True)
class ForceNetConfig:
    """Shape of the network; the defaults are the shipped model."""

    pads: int = 2
    taxels: int = 16
    history_ms: int = 20
    conv1_channels: int = 8
    token_dim: int = 16
    # 2x2 stride 2, no padding: each token sees its own 4x4 taxels. Against the earlier
    # 3x3/2 with padding 1 it halves the tokenizer's MACs (16k vs 37k), needs no padded
    # windows, and on the synthetic stand-in it fits better (held-out float RMSE 0.19 N
    # vs 0.28 N, same seed and samples): the MCU's 1 ms budget (issue 6) is what chose it.
    kernel: int = 2
    stride: int = 2
    padding: int = 0
    image_size: int = 32
    visual_channels: tuple[int, int] = (8, 16)
    visual_tokens: int = 4
    hidden: int = 32
    attention: str = "query"
    norm: Normalisation = field(default_factory=Normalisation)

    def __post_init__(self) -> None:
        if self.attention not in ("query", "full"):
            raise ValueError(f"attention must be 'query' or 'full' (got {self.attention!r})")
        side = int(math.isqrt(self.visual_tokens))
        if side * side != self.visual_tokens or self.image_size % (8 * side):
            raise ValueError(f"visual_tokens must be a square grid dividing the image/8 "
                             f"(got {self.visual_tokens})")

    @property
    def tactile_channels(self) -> int:
        """Input channels of the tokenizer: each pad now and its change."""
        return 2 * self.pads

    def conv_out(self, size: int) -> int:
        """Spatial size after one tokenizer convolution."""
        return (size + 2 * self.padding - self.kernel) // self.stride + 1

    @property
    def tactile_grid(self) -> tuple[int, int]:
        """(side after conv1, side after conv2)."""
        s1 = self.conv_out(self.taxels)
        return s1, self.conv_out(s1)

    @property
    def tactile_tokens(self) -> int:
        """Number of tactile tokens (positions after conv2)."""
        return self.tactile_grid[1] ** 2

    def to_dict(self) -> dict:
        """Plain JSON-able dict (tuples become lists)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> ForceNetConfig:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"unknown model config keys: {sorted(unknown)}")
        args = dict(data)
        if "norm" in args:
            args["norm"] = Normalisation(**{k: tuple(v) if isinstance(v, list) else v
                                            for k, v in args["norm"].items()})
        if "visual_channels" in args:
            args["visual_channels"] = tuple(args["visual_channels"])
        return cls(**args)


class TactileTokenizer(nn.Module):
    """Two k x k stride-s convs (2x2/2): [B][4][16][16] normalised -> tokens [B][D][16]."""

    def __init__(self, cfg: ForceNetConfig) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(cfg.tactile_channels, cfg.conv1_channels, cfg.kernel,
                               cfg.stride, cfg.padding)
        self.conv2 = nn.Conv2d(cfg.conv1_channels, cfg.token_dim, cfg.kernel, cfg.stride,
                               cfg.padding)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = torch.relu(self.conv2(torch.relu(self.conv1(x))))
        return y.flatten(2)


class QueryAttention(nn.Module):
    """Single learned query over tactile and visual tokens (folded form, see module doc)."""

    def __init__(self, cfg: ForceNetConfig) -> None:
        super().__init__()
        d = cfg.token_dim
        self.score_tactile = nn.Conv1d(d, 1, 1, bias=False)
        self.score_visual = nn.Conv1d(d, 1, 1, bias=False)
        self.out = nn.Linear(d, cfg.hidden)

    def scores(self, tac: torch.Tensor, vis: torch.Tensor) -> torch.Tensor:
        """Joint scores [B][N_t + K] (tactile first)."""
        return torch.cat([self.score_tactile(tac)[:, 0], self.score_visual(vis)[:, 0]], 1)

    def forward(self, tac: torch.Tensor, vis: torch.Tensor) -> torch.Tensor:
        attn = torch.softmax(self.scores(tac, vis), dim=1)
        n_t = tac.shape[2]
        pooled = (torch.einsum("bn,bdn->bd", attn[:, :n_t], tac)
                  + torch.einsum("bn,bdn->bd", attn[:, n_t:], vis))
        return self.out(pooled)


class FullAttention(nn.Module):
    """Single-head self-attention over all tokens, then mean pooling (float only)."""

    def __init__(self, cfg: ForceNetConfig) -> None:
        super().__init__()
        d = cfg.token_dim
        self.qkv = nn.Linear(d, 3 * d)
        self.proj = nn.Linear(d, d)
        self.out = nn.Linear(d, cfg.hidden)

    def forward(self, tac: torch.Tensor, vis: torch.Tensor) -> torch.Tensor:
        x = torch.cat([tac, vis], 2).transpose(1, 2)  # [B][N][D]
        q, k, v = self.qkv(x).chunk(3, dim=2)
        attn = torch.softmax(q @ k.transpose(1, 2) / math.sqrt(x.shape[2]), dim=2)
        y = x + self.proj(attn @ v)
        return self.out(y.mean(1))


class ForceNet(nn.Module):
    """Wrist image + tactile + proprio -> target grip force [N].

    ``forward(tactile, image, proprio)``: tactile float [B][4][16][16] raw counts
    (pad0, pad1 now; pad0, pad1 change over history_ms), image [B][3][32][32] in 0..1,
    proprio [B][3] raw (width_um, force_mN, velocity_um_s). Returns force [B] in N.
    """

    def __init__(self, cfg: ForceNetConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.visual = VisualEncoder(cfg)
        self.tokenizer = TactileTokenizer(cfg)
        self.attention = QueryAttention(cfg) if cfg.attention == "query" else FullAttention(cfg)
        self.proprio = nn.Linear(len(PROPRIO_NAMES), cfg.hidden)
        self.hidden = nn.Linear(cfg.hidden, cfg.hidden)
        self.head = nn.Linear(cfg.hidden, 1)
        self.set_normalisation(cfg.norm)

    def set_normalisation(self, norm: Normalisation) -> None:
        """Install input/output statistics (buffers, so they travel with state_dict)."""
        self.norm = norm
        for name, value in (("tactile_offset", norm.tactile_offset),
                            ("tactile_std", norm.tactile_std),
                            ("proprio_offset", norm.proprio_offset),
                            ("proprio_std", norm.proprio_std)):
            self.register_buffer(name, torch.tensor(value, dtype=torch.float32),
                                 persistent=False)

    def normalise_tactile(self, tactile: torch.Tensor) -> torch.Tensor:
        """Raw counts -> the tokenizer's input."""
        return (tactile - self.tactile_offset[:, None, None]) / self.tactile_std[:, None, None]

    def normalise_proprio(self, proprio: torch.Tensor) -> torch.Tensor:
        """Raw firmware units -> the proprio embedding's input."""
        return (proprio - self.proprio_offset) / self.proprio_std

    def mcu_forward(self, tactile: torch.Tensor, tokens: torch.Tensor,
                    proprio: torch.Tensor) -> torch.Tensor:
        """The MCU part from visual tokens [B][D][K]: normalised force [B]."""
        tac = self.tokenizer(self.normalise_tactile(tactile))
        h = torch.relu(self.attention(tac, tokens) + self.proprio(self.normalise_proprio(proprio)))
        h = torch.relu(self.hidden(h))
        return self.head(h)[:, 0]

    def forward(self, tactile: torch.Tensor, image: torch.Tensor,
                proprio: torch.Tensor) -> torch.Tensor:
        z = self.mcu_forward(tactile, self.visual(image), proprio)
        return z * self.norm.force_std_N + self.norm.force_mean_N


FULL_SCALE_N = HARD_CEILING_mN / 1000
"""Largest grip force of the gripper [N]; the paper's action encoding is relative to it."""


def force_to_action(force_N: torch.Tensor, full_scale_N: float = FULL_SCALE_N) -> torch.Tensor:
    """The paper's gripper action: force / full scale in [0, 1] (-1, not produced here, = open)."""
    return torch.clamp(force_N / full_scale_N, 0.0, 1.0)


def action_to_force(action: torch.Tensor, full_scale_N: float = FULL_SCALE_N) -> torch.Tensor:
    """Inverse of :func:`force_to_action`; negative actions (open) give 0 N."""
    return torch.clamp(action, 0.0, 1.0) * full_scale_N


def tactile_input(now: torch.Tensor, prev: torch.Tensor) -> torch.Tensor:
    """Stack pads now [B][2][16][16] and their change since ``prev`` -> [B][4][16][16]."""
    now = now.to(torch.float32)
    return torch.cat([now, now - prev.to(torch.float32)], 1)


@dataclass(frozen=True)
class LayerCost:
    """One MCU layer's multiply-accumulates and element-wise work."""

    name: str
    op: str
    macs: int
    elements: int  # outputs of element-wise ops (softmax, add, input quantization)


def mac_count(cfg: ForceNetConfig) -> list[LayerCost]:
    """Per-layer cost of the MCU part (the visual encoder runs on the host, not counted)."""
    c_in, c1, d, k = cfg.tactile_channels, cfg.conv1_channels, cfg.token_dim, cfg.kernel
    s1, s2 = cfg.tactile_grid
    n_t, n_v, h = cfg.tactile_tokens, cfg.visual_tokens, cfg.hidden
    n = n_t + n_v
    layers = [
        LayerCost("input_quant", "quantize", 0, c_in * cfg.taxels**2 + len(PROPRIO_NAMES)),
        LayerCost("conv1", "conv2d", s1 * s1 * c1 * c_in * k * k, 0),
        LayerCost("conv2", "conv2d", s2 * s2 * d * c1 * k * k, 0),
    ]
    if cfg.attention == "query":
        layers += [
            LayerCost("score_tactile", "conv2d", n_t * d, 0),
            LayerCost("score_visual", "conv2d", n_v * d, 0),
            LayerCost("softmax", "softmax", 0, n),
            LayerCost("pool_tactile", "batch_matmul", n_t * d, 0),
            LayerCost("pool_visual", "batch_matmul", n_v * d, 0),
            LayerCost("pool_add", "add", 0, d),
            LayerCost("attn_out", "fully_connected", d * h, 0),
        ]
    else:
        layers += [
            LayerCost("qkv", "fully_connected", n * d * 3 * d, 0),
            LayerCost("scores", "batch_matmul", n * n * d, 0),
            LayerCost("softmax", "softmax", 0, n * n),
            LayerCost("attn_values", "batch_matmul", n * n * d, 0),
            LayerCost("proj", "fully_connected", n * d * d, 0),
            LayerCost("residual_add", "add", 0, n * d),
            LayerCost("mean_pool", "fully_connected", n * d, 0),
            LayerCost("attn_out", "fully_connected", d * h, 0),
        ]
    layers += [
        LayerCost("proprio", "fully_connected", len(PROPRIO_NAMES) * h, 0),
        LayerCost("merge_add", "add", 0, h),
        LayerCost("hidden", "fully_connected", h * h, 0),
        LayerCost("head", "fully_connected", h, 0),
    ]
    return layers


def total_macs(cfg: ForceNetConfig) -> int:
    """Sum of :func:`mac_count` over the MCU layers."""
    return sum(layer.macs for layer in mac_count(cfg))
