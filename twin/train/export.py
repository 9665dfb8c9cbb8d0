"""Shipping trained classifiers: a models folder of weights plus its model card.

``twin models export --runs DIR --out DIR`` takes the best epoch of each classifier of a
training folder (``DIR/occupancy`` and ``DIR/piece``, as ``twin train`` writes them), stores the
weights (float16 when that keeps the accuracy, measured), and writes the model card: the data
set (its generator settings and manifest hash), each classifier's recipe (the run's settings, a
warm start included), the figures (validation, and whole boards of a data set split read with
each decoder, at float32 and float16), the SHA-256 and size of every weights file, and the
licence. The shipped weights (:mod:`twin.perception.shipped`) are written this way.

The folder is staged beside ``--out`` and put in place at the end, so an export that fails
leaves the previous weights as they were.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path

from twin.files import sha256_file, write_json_atomic
from twin.machine import commit
from twin.perception.classifier import load_checkpoint
from twin.perception.recognize import find_checkpoint
from twin.perception.shipped import CARD_JSON, CARD_MARKDOWN, TASKS
from twin.train.board_eval import score_boards
from twin.train.checkpoint import save_checkpoint
from twin.train.errors import ExportError

__all__ = ["CARD_FORMAT", "LICENCE", "export_models", "card_markdown"]

CARD_FORMAT = "chess-twin-model-card"
#: The weights are the project's work, trained on its own renders: the project's licence.
LICENCE = "Apache-2.0 (the chess-twin project's licence; trained only on the twin's own renders)"


def _json(path: Path) -> dict:
    try:
        return json.loads(path.read_text()) if path.is_file() else {}
    except (OSError, ValueError):
        return {}


def _recipe(run: Path, meta: dict) -> dict:
    """What a run did, from its saved settings and summary (``twin train``'s files)."""
    config, summary = _json(run / "config.json"), _json(run / "summary.json")
    history = summary.get("history", [])
    training = meta.get("training", config)
    return {
        "arch": meta.get("arch"), "input_hw": meta.get("input_hw"),
        "epochs": f"{training.get('epochs_head')}+{training.get('epochs_all')}",
        "lr_head": training.get("lr_head"), "lr_all": training.get("lr_all"),
        "cosine": training.get("cosine"), "batch_size": training.get("batch_size"),
        "seed": training.get("seed"), "amp": training.get("amp"),
        "max_train_images": (training.get("notes") or {}).get("max_train"),
        "warm_start": training.get("pretrained") or training.get("base"),
        "train_crops_per_epoch": history[-1].get("train_crops") if history else None,
        "training_seconds": summary.get("seconds_training"), "device": summary.get("device"),
        "best_epoch": (summary.get("best") or {}).get("epoch"),
        "val_accuracy": (summary.get("best") or {}).get("val_accuracy"),
        "val_accuracy_by_epoch": [h.get("val_accuracy") for h in history],
    }


def _data_record(data: str | os.PathLike) -> dict:
    folder = Path(data)
    manifest = folder / "manifest.json"
    m = _json(manifest)
    config = m.get("config") or {}
    return {"folder_name": folder.name, "manifest_sha256": sha256_file(manifest)
            if manifest.is_file() else None,
            "pgn": Path(config["pgn"]).name if config.get("pgn") else "seeded self-play",
            "pgn_sha256": config.get("pgn_sha256"), "positions": config.get("positions"),
            "seed": config.get("seed"), "size": [config.get("width"), config.get("height")],
            "splits": m.get("splits"),
            "command": (f"twin datagen --pgn {Path(config['pgn']).name if config.get('pgn') else ''}"
                        f" --positions {config.get('positions')} --seed {config.get('seed')}"
                        f" --width {config.get('width')} --height {config.get('height')}")}


def export_models(runs: str | os.PathLike, out: str | os.PathLike, *, half: bool = True,
                  data: str | os.PathLike | None = None, split: str = "test",
                  max_boards: int | None = None, notes: list[str] | None = None,
                  previous_card: dict | None = None,
                  progress: Callable[[str], None] = print) -> dict:
    """Export the best checkpoints of ``runs`` into the models folder ``out``; return the card.

    Args:
        runs: Folder with ``occupancy`` and ``piece`` (training runs or checkpoints).
        out: The models folder to write (replaced at the end, only on success).
        half: Try float16 weights; kept only if no figure of ``data`` falls (without ``data``
            there is nothing to measure it on, and float32 is kept).
        data: A ``twin datagen`` folder whose ``split`` is read whole with both decoders.
        max_boards: Read only the split's first boards.
        notes: Lines for the card's history (what this step was, e.g. a warm start).
        previous_card: The card of the weights this export replaces: its history is kept.

    Raises:
        CheckpointError: A missing or corrupt checkpoint.
    """
    runs, out = Path(runs), Path(out)
    sources = {task: find_checkpoint(runs, task) for task in TASKS}
    stage = out.parent / f".{out.name}.export"
    shutil.rmtree(stage, ignore_errors=True)
    variants = ["float32", "float16"] if half else ["float32"]
    metas: dict[str, dict] = {}
    for task, src in sources.items():
        model, meta = load_checkpoint(src)
        metas[task] = meta
        keep = {k: v for k, v in meta.items() if k not in ("format", "version", "model_sha256",
                                                            "weights_dtype")}
        keep["exported_from_sha256"] = meta["model_sha256"]
        for dtype in variants:
            save_checkpoint(stage / dtype / task, model, keep, weights_dtype=dtype)
    figures: dict[str, dict] = {}
    if data is not None:
        for dtype in variants:
            progress(f"models export: reading the {split} split with the {dtype} weights")
            figures[dtype] = score_boards(stage / dtype, data, split=split,
                                          max_boards=max_boards, progress=progress)
    chosen = "float32"
    if half and data is not None:
        worse = [name for name, f in figures["float16"]["decoders"].items()
                 if f["wrong_squares"] > figures["float32"]["decoders"][name]["wrong_squares"]]
        chosen = "float32" if worse else "float16"
        progress(f"models export: float16 {'loses squares with ' + ', '.join(worse) if worse else 'reads as float32 does'}"
                 f"; keeping {chosen}")
    final = stage / "final"
    (stage / chosen).rename(final)
    weights = {task: {"file": f"{task}/model.pt",
                      "sha256": sha256_file(final / task / "model.pt"),
                      "bytes": (final / task / "model.pt").stat().st_size, "dtype": chosen,
                      "exported_from_sha256": metas[task]["model_sha256"]} for task in TASKS}
    # The data set the classifiers were trained on (the runs record its folder), else --data.
    run_notes = [(metas[t].get("training") or {}).get("notes") or {} for t in TASKS]
    folders = [n.get("data") for n in run_notes if n.get("data") and Path(n["data"]).is_dir()]
    trained_on = folders[0] if folders else data
    history = list((previous_card or {}).get("history", []))
    history.append({"date": _dt.date.today().isoformat(), "commit": commit(),
                    "notes": notes or [],
                    "recipes": {task: _recipe(src.parent if src.name == "best" else src,
                                              metas[task]) for task, src in sources.items()}})
    card = {
        "format": CARD_FORMAT, "version": 1, "licence": LICENCE,
        "data": _data_record(trained_on) if trained_on is not None else None,
        "recipe": history[-1]["recipes"],
        "figures": {"split": split, "weights": chosen, "by_weights": figures},
        "weights": weights, "history": history,
        "intended_use": "the twin's hand-camera renders (its board, pieces and ZED2 views); "
                        "not yet real photos (issue #14's sim-to-real part)",
    }
    write_json_atomic(final / CARD_JSON, card, sort_keys=False)
    (final / CARD_MARKDOWN).write_text(card_markdown(card))
    if out.exists():
        old = stage / "previous"
        out.rename(old)
    final.rename(out)
    shutil.rmtree(stage, ignore_errors=True)
    return card


def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.2f} %"


def card_markdown(card: dict) -> str:
    """The model card as a page."""
    lines = ["# Model card: the shipped occupancy and piece classifiers", "",
             "Written by `twin models export` from `card.json` beside it; do not edit by hand.", "",
             f"- Licence: {card['licence']}", f"- Intended use: {card['intended_use']}", ""]
    data = card.get("data")
    if data:
        lines += ["## Data", "",
                  f"- `{data['command']}` ({data['pgn']}, SHA-256 {str(data['pgn_sha256'])[:12]}...;"
                  f" splits {data['splits']}; manifest SHA-256 {str(data['manifest_sha256'])[:12]}...)", ""]
    lines += ["## Recipe (the last step)", "",
              "| task | arch | input | epochs | lr head / all | cosine | train images | crops an epoch | "
              "training s | device | best epoch | val accuracy | warm start |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for task, r in card["recipe"].items():
        lines.append(f"| {task} | {r['arch']} | {r['input_hw']} | {r['epochs']} | {r['lr_head']} / "
                     f"{r['lr_all']} | {r['cosine']} | {r['max_train_images'] or 'all'} | "
                     f"{r['train_crops_per_epoch']} | {r['training_seconds']} | {r['device']} | "
                     f"{r['best_epoch']} | {_pct(r['val_accuracy'])} | {r['warm_start'] or 'none'} |")
    fig = card["figures"]
    if fig["by_weights"]:
        lines += ["", f"## Figures: whole boards of the `{fig['split']}` split, labelled corners", "",
                  "| weights | decoder | boards | per square | boards without error |",
                  "|---|---|---|---|---|"]
        for dtype, f in fig["by_weights"].items():
            for name, d in f["decoders"].items():
                lines.append(f"| {dtype}{' (shipped)' if dtype == fig['weights'] else ''} | {name} | "
                             f"{f['boards']} | {_pct(d['per_square_accuracy'])} | "
                             f"{_pct(d['boards_without_error'])} |")
    lines += ["", "## Weights", "", "| file | dtype | bytes | SHA-256 |", "|---|---|---|---|"]
    for w in card["weights"].values():
        lines.append(f"| {w['file']} | {w['dtype']} | {w['bytes']} | `{w['sha256']}` |")
    lines += ["", "## History", ""]
    for step in card["history"]:
        lines.append(f"- {step['date']} (commit {step['commit']}): "
                     + ("; ".join(step["notes"]) or "exported")
                     + ". " + ", ".join(f"{t} {r['arch']} {r['epochs']} epochs, val "
                                        f"{_pct(r['val_accuracy'])}, warm start "
                                        f"{r['warm_start'] or 'none'}"
                                        for t, r in step["recipes"].items()))
    return "\n".join(lines) + "\n"


def check_out_folder(runs: Path, out: Path) -> None:
    """Refuse an ``out`` that would swallow the runs it reads."""
    try:
        out.resolve().relative_to(runs.resolve())
    except ValueError:
        return
    raise ExportError(f"models export: --out {out} lies inside --runs {runs}")
