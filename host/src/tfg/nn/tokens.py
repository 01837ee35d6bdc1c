# SPDX-License-Identifier: Apache-2.0
"""The host half of RETAF at camera rate: wrist image -> int8 visual tokens for the gripper.

``WristEncoder(model_dir)`` loads the checkpoint (the float visual encoder) and its
``quantized.json`` (the tokens' scale and zero point the firmware's model was exported
with); ``encode(image)`` gives int8 [tokens][dim], token-major as the link carries them
(``Gripper.send_visual_tokens``). The firmware refuses tokens of another scale, so the
model directory must be the one its force_net_model.c was generated from.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from tfg.nn.quantize import QModel, quantize_tokens
from tfg.nn.train import load_checkpoint


class WristEncoder:
    """Visual encoder + token quantization of one exported model."""

    def __init__(self, model_dir: Path) -> None:
        self.model = load_checkpoint(Path(model_dir))
        self.qmodel = QModel.load(Path(model_dir))
        spec = self.qmodel.tensors[self.qmodel.doc["inputs"]["visual"]["tensor"]]
        self.scale = float(spec["scale"])
        """Dequantisation scale of the tokens (real = (raw - zero point) * scale)."""

    def encode(self, image: np.ndarray) -> np.ndarray:
        """Tokens int8 [tokens][dim] of one image float [3][S][S] in 0..1."""
        with torch.no_grad():
            tokens = self.model.visual(torch.from_numpy(np.asarray(image, np.float32)[None]))[0]
        return np.ascontiguousarray(quantize_tokens(self.qmodel, tokens.numpy()).T)
