# SPDX-License-Identifier: Apache-2.0
"""``tfg train force-net``, ``tfg quantize``, ``tfg export``: the force network's path
from data to the C weight header the firmware builds with."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tfg.cli import args as cli_args
from tfg.cli import output

DEFAULT_MODEL_DIR = "models/force_net"


#: Counts (samples, epochs, threads...): a bound keeps 1e99 from running for ever.
_positive_int = cli_args.number(1, 10**9, integer=True)
_non_negative_int = cli_args.number(0, 10**9, integer=True)


def add_parser(sub: argparse._SubParsersAction) -> None:
    train = sub.add_parser("train", help="train a network (force-net: the RETAF force policy)",
                           description="Train a network on CPU.")
    train_sub = train.add_subparsers(dest="train_command", metavar="WHAT", required=True)
    fn = train_sub.add_parser(
        "force-net", help="the force adaptation network (synthetic stand-in or hil_sim data)",
        description="Train the force adaptation network (wrist view + tactile + proprio -> "
                    "target grip force, MSE) on hil_sim demonstrations (--data sim, the "
                    "default: scripted grasps of the five objects in the plant and tactile "
                    "pad model, hil_sim.datasets.force_demos) or on the synthetic stand-in "
                    "(--data synthetic, tfg.nn.synthetic). Writes weights.safetensors (plain "
                    "state_dict) and config.json (config + normalisation + data).")
    fn.add_argument("--out", type=Path, default=Path(DEFAULT_MODEL_DIR),
                    help=f"checkpoint directory (default {DEFAULT_MODEL_DIR})")
    fn.add_argument("--samples", type=_positive_int, default=4000,
                    help="training samples (default 4000)")
    fn.add_argument("--epochs", type=_positive_int, default=30, help="epochs (default 30)")
    fn.add_argument("--seed", type=cli_args.SEED, default=0, help="data + init seed")
    fn.add_argument("--batch-size", type=_positive_int, default=128,
                    help="samples per optimiser step (default 128)")
    fn.add_argument("--lr", type=cli_args.number(0.0, 10.0, above_lo=True), default=5e-3,
                    help="peak learning rate (one-cycle)")
    fn.add_argument("--attention", choices=("query", "full"), default="query",
                    help="single learned query (shipped, int8) or full self-attention "
                         "(float comparison only)")
    fn.add_argument("--threads", type=_positive_int, default=None,
                    help="torch CPU threads (default: torch's choice)")
    fn.add_argument("--val-samples", type=_positive_int, default=1000,
                    help="held-out samples for the reported RMSE (default 1000)")
    fn.add_argument("--data", choices=("synthetic", "sim"), default="sim",
                    help="training data: hil_sim demonstrations (default) or the "
                         "synthetic stand-in")
    fn.add_argument("--workers", type=_positive_int, default=1,
                    help="processes generating --data sim trials (default 1; same data "
                         "for any count)")
    fn.set_defaults(run=_run_train)

    q = sub.add_parser(
        "quantize", help="int8 post-training quantization (+ optional QAT) of a checkpoint",
        description="Calibrate on a draw of the data the checkpoint was trained on "
                    "(synthetic or hil_sim demonstrations, from its config.json), quantize to "
                    "int8 (the arithmetic of firmware/core/nn/nn_fixed.h), run the integer "
                    "reference over held-out data and "
                    "report float vs int8 force error. Writes quantized.json beside the "
                    "checkpoint. --qat-epochs fine-tunes on the training draw of that same "
                    "data set first.")
    q.add_argument("--model", type=Path, default=Path(DEFAULT_MODEL_DIR),
                   help=f"checkpoint directory (default {DEFAULT_MODEL_DIR})")
    q.add_argument("--calib-samples", type=_positive_int, default=1000,
                   help="samples that set the int8 ranges (default 1000)")
    q.add_argument("--eval-samples", type=_positive_int, default=500,
                   help="held-out samples for the error report (default 500)")
    q.add_argument("--qat-epochs", type=_non_negative_int, default=0,
                   help="quantization-aware fine-tuning epochs before PTQ; >0 rewrites "
                        "weights.safetensors with the fine-tuned weights (default 0: PTQ only)")
    q.add_argument("--json", action="store_true", help="print the report as JSON")
    q.set_defaults(run=_run_quantize)

    ex = sub.add_parser(
        "export", help="write the C weight header/source of a quantized model",
        description="Generate force_net_model.h/.c (layer table, weights, exp table, input "
                    "constants, arena size, model hash, schema version) and MODEL_CARD.md "
                    "from quantized.json. --check regenerates in memory and exits 1 naming "
                    "any stale file.")
    ex.add_argument("--model", type=Path, default=Path(DEFAULT_MODEL_DIR),
                    help=f"checkpoint directory with quantized.json (default {DEFAULT_MODEL_DIR})")
    ex.add_argument("--out", type=Path, default=None,
                    help="output directory (default: the model directory)")
    ex.add_argument("--check", action="store_true",
                    help="do not write; exit 1 if a generated file is missing or stale")
    ex.set_defaults(run=_run_export)


def _run_train(args: argparse.Namespace) -> int:
    import torch

    from tfg.cli import progress
    from tfg.nn.model import ForceNetConfig
    from tfg.nn.train import DATA_KINDS, save_checkpoint, train

    if args.threads:
        torch.set_num_threads(args.threads)
    if not args.lr > 0:
        raise ValueError(f"--lr must be > 0 (got {args.lr})")
    # The synthetic stand-in is drawn at once: only the simulated demonstrations take a while.
    meter = progress.Meter(args.samples + args.val_samples, "sim demonstrations",
                           enabled=args.data == "sim" and not args.quiet, unit="sample")
    try:
        result = train(ForceNetConfig(attention=args.attention), samples=args.samples,
                       epochs=args.epochs, seed=args.seed, batch_size=args.batch_size,
                       lr=args.lr, val_samples=args.val_samples,
                       log=None if args.quiet else lambda line: print(line, file=sys.stderr),
                       data_kind=args.data, workers=args.workers, on_samples=meter.to)
    finally:
        meter.close()
    command = (f"tfg train force-net --out {args.out} --samples {args.samples} "
               f"--epochs {args.epochs} --seed {args.seed} --batch-size {args.batch_size} "
               f"--lr {args.lr} --attention {args.attention} --data {args.data}")
    save_checkpoint(result.model, args.out, {
        "command": command, "data": DATA_KINDS[args.data], "data_kind": args.data,
        "samples": args.samples, "epochs": args.epochs, "seed": args.seed,
        "final_train_loss": round(result.train_loss[-1], 6),
        "val_rmse_N": round(result.val_rmse_N, 4),
        "val_per_task_rmse_N": {k: round(v, 4) for k, v in
                                result.val_per_task_rmse_N.items()}})
    per_task = ", ".join(f"{k} {v:.3f}" for k, v in result.val_per_task_rmse_N.items())
    print(f"trained in {result.seconds:.1f} s on {DATA_KINDS[args.data]}: held-out float RMSE "
          f"{result.val_rmse_N:.3f} N ({per_task}); wrote {args.out}")
    return 0


def _run_quantize(args: argparse.Namespace) -> int:
    from tfg.nn import quantize
    from tfg.nn.train import (
        DATA_KINDS,
        VALIDATION_SEED_OFFSET,
        load_checkpoint,
        load_config,
        make_data,
        save_checkpoint,
    )

    model = load_checkpoint(args.model)
    _, doc = load_config(args.model)
    training = dict(doc.get("training", {}))
    seed = int(training.get("seed", 0))
    data_kind = str(training.get("data_kind", "synthetic"))
    if data_kind not in DATA_KINDS:
        raise ValueError(f"{args.model}: config.json names data set {data_kind!r}, which this "
                         f"tfg does not know (one of {', '.join(DATA_KINDS)}): retrain it")
    qat_losses: list[float] = []
    if args.qat_epochs:
        from tfg.nn.qat import qat_data, qat_finetune

        qat_losses = qat_finetune(
            model, qat_data(int(training.get("samples", 4000)), seed, data_kind),
            epochs=args.qat_epochs, seed=seed, log=lambda line: print(line, file=sys.stderr))
        training["qat"] = {"epochs": args.qat_epochs, "data": DATA_KINDS[data_kind],
                           "final_loss": round(qat_losses[-1], 6)}
        save_checkpoint(model, args.model, training)
    if data_kind == "synthetic":
        qmodel = quantize.quantize_checkpoint(model, args.model, args.calib_samples, seed)
    else:  # calibrate on the data the model was trained for (a draw it never saw)
        qmodel = _quantize_on(model, args.model, data_kind, args.calib_samples, seed)
    held_out = make_data(data_kind, args.eval_samples, seed + VALIDATION_SEED_OFFSET)
    report = quantize.evaluate(qmodel, model, held_out)
    qmodel.doc["meta"]["evaluation_data"] = DATA_KINDS[data_kind]
    qmodel.doc["meta"]["evaluation"] = {
        "samples": report.samples, "seed": seed + VALIDATION_SEED_OFFSET,
        "float_rmse_N": round(report.float_rmse_N, 4),
        "int8_rmse_N": round(report.int8_rmse_N, 4),
        "int8_vs_float_rmse_N": round(report.int8_vs_float_rmse_N, 4),
        "int8_vs_float_max_N": round(report.int8_vs_float_max_N, 4),
        "per_task_int8_vs_float_rmse_N": {k: round(v, 4) for k, v in
                                          report.per_task_int8_vs_float_rmse_N.items()},
        "per_task_float_rmse_N": {k: round(v, 4) for k, v in
                                  report.per_task_float_rmse_N.items()},
        "per_task_int8_rmse_N": {k: round(v, 4) for k, v in
                                 report.per_task_int8_rmse_N.items()},
        "input_clamped": report.input_clamped, "qat_epochs": args.qat_epochs}
    path = qmodel.save(args.model)
    if args.json:
        output.emit(qmodel.doc["meta"]["evaluation"], indent=2)
    else:
        print(f"int8 vs float on {report.samples} held-out samples: "
              f"RMS {report.int8_vs_float_rmse_N:.3f} N, max {report.int8_vs_float_max_N:.3f} N"
              f" (float vs label {report.float_rmse_N:.3f} N, int8 vs label "
              f"{report.int8_rmse_N:.3f} N); wrote {path}")
    return 0


def _quantize_on(model, model_dir: Path, data_kind: str, samples: int, seed: int):
    """PTQ of ``model`` calibrated on ``samples`` of ``data_kind`` (not the synthetic draw)."""
    from tfg.nn import quantize
    from tfg.nn.train import DATA_KINDS, WEIGHTS_FILE, make_data, to_tensors

    calib_seed = seed + quantize.CALIBRATION_SEED_OFFSET
    data = to_tensors(make_data(data_kind, samples, calib_seed))
    meta: dict = {"calibration": {"samples": samples, "seed": calib_seed,
                                  "data": DATA_KINDS[data_kind]}}
    if (model_dir / WEIGHTS_FILE).exists():
        meta["weights_sha256"] = quantize.file_sha256(model_dir / WEIGHTS_FILE)
    return quantize.build_qmodel(model, quantize.calibrate(model, data), meta)


def _run_export(args: argparse.Namespace) -> int:
    from tfg.nn import export

    out = args.out or args.model
    if args.check:
        stale = export.check(args.model, out)
        if stale:
            raise RuntimeError(f"stale generated file(s): {', '.join(stale)} (regenerate with "
                               f"`tfg export --model {args.model} --out {out}`)")
        print(f"{out}: generated files are up to date")
        return 0
    written = export.export(args.model, out)
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def add_bench_parser(bench_sub: argparse._SubParsersAction) -> None:
    """``tfg bench nn-host``, registered by bench_cmd."""
    nn_host = bench_sub.add_parser(
        "nn-host", help="float inference time of the force network in PyTorch on this CPU",
        description="Per-call (batch 1) float inference time of the force network in "
                    "PyTorch on this CPU: the whole network and the MCU part alone.")
    nn_host.add_argument("--model", type=Path, default=Path(DEFAULT_MODEL_DIR),
                         help=f"checkpoint directory (default {DEFAULT_MODEL_DIR})")
    nn_host.add_argument("--calls", type=_positive_int, default=500,
                         help="timed calls per measurement (default 500)")
    nn_host.add_argument("--threads", type=_positive_int, default=None,
                         help="torch CPU threads (default: torch's choice)")
    nn_host.add_argument("--json", action="store_true", help="print results as JSON")
    nn_host.set_defaults(run=_run_bench_host)


def _run_bench_host(args: argparse.Namespace) -> int:
    import torch

    from tfg.nn.bench_host import bench_host

    if args.threads:
        torch.set_num_threads(args.threads)
    result = bench_host(args.model, args.calls)
    if args.json:
        output.emit(result.as_dict(), indent=2)
    else:
        print(result.render())
    return 0
