"""A game's records in its output folder, written as the game goes so that a killed game resumes.

* ``game.json``: the settings the game was started with (``--resume`` checks them);
* ``log.jsonl``: one record per completed ply, flushed and synced before the next ply begins;
  a last line torn by a kill is dropped on resume;
* ``game.pgn``: python-chess's PGN writer, rewritten (atomically) after every ply, headers with
  the seed and both players;
* ``explanations.txt``: the robot's explanation of each of its moves, appended;
* at the end, ``summary.json`` (:func:`summarize`) and ``timing.png`` (:func:`timing_chart`,
  like the paper's Fig. 13).
"""

from __future__ import annotations

import datetime
import json
import os
from pathlib import Path

import chess
import chess.pgn

from twin.files import write_atomic, write_json_atomic
from twin.game.errors import GameError

LOG = "log.jsonl"
SETTINGS = "game.json"
PGN = "game.pgn"
SUMMARY = "summary.json"
EXPLANATIONS = "explanations.txt"
TIMING = "timing.png"
#: Settings a resumed game must share with the one it continues.
RESUME_KEYS = ("fen", "white", "black", "seed", "perception", "models", "capture_size", "replay",
               "game", "depth", "human_elo", "human_depth", "belief", "speed")
#: The real robot's game (SPEC, "Measured on the real robot"), beside the twin's mix.
PAPER_MIX = {"robot_moves": 49, "captures": 7, "hops": 6, "castling": 1, "slides": 35,
             "robot_move_s": 7.33, "capture_move_s": 6.24}


class GameRecord:
    """The output folder of one game (see the module docstring).

    Raises:
        GameError: Without ``resume``, a folder that holds a game already; with it, a folder
            holding none, one started with other settings (named), or a game that halted.
    """

    def __init__(self, out: str | os.PathLike, settings: dict, resume: bool = False) -> None:
        self.out = Path(out)
        self.settings = settings
        path = self.out / SETTINGS
        if resume:
            if not path.is_file():
                raise GameError(f"--resume: {self.out} holds no game to resume (no {SETTINGS})")
            saved = json.loads(path.read_text())
            given = json.loads(json.dumps(settings))  # as saved: tuples become lists
            for key in RESUME_KEYS:
                if saved.get(key) != given.get(key):
                    raise GameError(f"--resume: the game in {self.out} was started with "
                                    f"{key}={saved.get(key)!r}, not {settings.get(key)!r}")
            self.records = self._read_log()
            if self.records and self.records[-1].get("halt"):
                last = self.records[-1]
                raise GameError(f"--resume: the game in {self.out} halted at ply {last['ply']} "
                                f"({last['halt']}); it cannot go on: start a new game")
        else:
            if path.exists() or (self.out / LOG).exists():
                raise GameError(f"--out {self.out} holds a game already: give --resume to "
                                "continue it, or another folder")
            self.out.mkdir(parents=True, exist_ok=True)
            write_json_atomic(path, settings)
            (self.out / LOG).write_text("")
            (self.out / EXPLANATIONS).write_text("")
            self.records = []

    def _read_log(self) -> list[dict]:
        """Return the completed plies; a torn last line (a kill mid-write) is cut off the file."""
        log = self.out / LOG
        if not log.exists():
            return []
        records, good = [], 0
        raw = log.read_bytes()
        for line in raw.splitlines(keepends=True):
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:
                break
            if not line.endswith(b"\n"):
                records.pop()
                break
            good += len(line)
        if good != len(raw):
            with open(log, "r+b") as fh:
                fh.truncate(good)
        return records

    def append(self, record: dict) -> None:
        """Add a completed ply's record, on disk before this returns."""
        with open(self.out / LOG, "a") as fh:
            fh.write(json.dumps(record) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        self.records.append(record)

    def explanation(self, ply: int, san: str, text: str) -> None:
        """Append the robot's explanation of its move."""
        with open(self.out / EXPLANATIONS, "a") as fh:
            fh.write(f"ply {ply}, {san}: {text}\n")

    def write_pgn(self, board: chess.Board, white: str, black: str, result: str = "*") -> None:
        """Write the game so far (the board's move stack from its root) as PGN."""
        game = chess.pgn.Game.from_board(board)
        game.headers["Event"] = "chess-twin simulated game"
        game.headers["Site"] = "chess-twin (MuJoCo)"
        game.headers["Date"] = datetime.date.today().strftime("%Y.%m.%d")
        game.headers["White"], game.headers["Black"] = white, black
        game.headers["Result"] = result
        game.headers["Seed"] = str(self.settings.get("seed"))
        game.headers["Perception"] = str(self.settings.get("perception"))
        exporter = chess.pgn.StringExporter(headers=True, variations=False, comments=False)
        write_atomic(self.out / PGN, (game.accept(exporter) + "\n").encode())

    def write_summary(self, summary: dict) -> None:
        write_json_atomic(self.out / SUMMARY, summary)


def _mean(values: list[float]) -> float | None:
    return round(sum(values) / len(values), 3) if values else None


def summarize(records: list[dict], settings: dict, result: str, halted: str | None) -> dict:
    """Return the game's summary: plies, result, errors, the move mix and the timings."""
    robot = [r for r in records if r["side_kind"] == "robot"]
    human = [r for r in records if r["side_kind"] == "human"]
    kinds = [r["move"]["kind"] for r in robot]
    undetected = sum(1 for r in records if r.get("undetected_perception_error"))
    grasps = [g for r in robot for g in r["move"].get("grasps", [])]
    return {
        "plies": len(records), "result": result, "halted": halted,
        "perception": settings.get("perception"), "seed": settings.get("seed"),
        "undetected_perception_errors": undetected,
        "retries": sum(r.get("perception", {}).get("retries", 0) for r in records),
        "robot_moves": len(robot), "human_moves": len(human),
        "captures": sum(r["move"]["capture"] for r in robot),
        "hops": kinds.count("hop"), "castling": kinds.count("castling"),
        "slides": kinds.count("slide"), "en_passant": kinds.count("en_passant"),
        "promotions": kinds.count("promotion"),
        "grasps": len(grasps), "grasps_ok": sum(1 for g in grasps if g),
        "placements_off_centre": sum(len(r.get("off_centre_mm", {})) for r in robot),
        "pieces_pushed": sum(len(r.get("pushed_mm", {})) for r in robot),
        "captures_outside_box": sum(len(r.get("outside_box_mm", {})) for r in robot),
        "recoveries": sum(len(r["move"].get("regrasps", [])) for r in robot),
        "robot_move_s": _mean([r["timing"]["execution_sim_s"] for r in robot]),
        "capture_move_s": _mean([r["timing"]["execution_sim_s"] for r in robot
                                 if r["move"]["capture"]]),
        "detection_s": _mean([r["timing"]["detection_s"] for r in records
                              if r["timing"].get("detection_s") is not None]),
        "evaluation_s": _mean([r["timing"]["evaluation_s"] for r in human]),
        "search_s": _mean([r["timing"]["search_s"] for r in robot]),
        "wall_s_per_ply": _mean([r["timing"]["wall_s"] for r in records]),
        "simulated_s": round(sum(r["timing"].get("simulated_s", 0.0) for r in records), 2),
        "paper": PAPER_MIX,
    }


def timing_chart(records: list[dict], path: str | os.PathLike) -> Path | None:
    """Draw the phases of each robot move as stacked bars (the paper's Fig. 13); None: no move.

    Detection and evaluation are those of the human move before it; detection, evaluation and
    search are wall seconds here, the execution is simulated seconds (what the arm would take).
    """
    from twin.figures import pyplot, save_png

    robot = [r for r in records if r["side_kind"] == "robot"]
    if not robot:
        return None
    by_ply = {r["ply"]: r for r in records}
    phases = {"detection": [], "evaluation": [], "search": [], "execution": []}
    for r in robot:
        before = by_ply.get(r["ply"] - 1, {}).get("timing", {})
        phases["detection"].append(before.get("detection_s") or 0.0)
        phases["evaluation"].append(before.get("evaluation_s") or 0.0)
        phases["search"].append(r["timing"]["search_s"])
        phases["execution"].append(r["timing"]["execution_sim_s"])
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 4))
    x = [r["ply"] for r in robot]
    bottom = [0.0] * len(x)
    for name, values in phases.items():
        ax.bar(x, values, bottom=bottom, label=name, width=1.2)
        bottom = [b + v for b, v in zip(bottom, values)]
    ax.set_xticks(x)
    ax.set_xlabel("ply of the robot's move")
    ax.set_ylabel("seconds")
    ax.set_title("time per robot move (execution: simulated s; the others: wall s here)")
    ax.legend(loc="upper right")
    fig.tight_layout()
    return save_png(fig, path)
