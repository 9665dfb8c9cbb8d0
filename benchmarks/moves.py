"""Benchmark: moves of every kind from real games, carried out by the simulated robot.

Takes ``--per-kind`` moves (default 50) of each kind (slide, hop, capture, castling, en passant,
promotion) from the positions of real games (the PGN at ``$CHESS_TWIN_DATA/fischer.pgn`` or
``--pgn PATH``), builds each position's scene once, and carries the move out at each speed scale
(default: the real robot's 0.6 and the Panda's full limits, 1.0), from the start pose back to
it. It reports per kind and speed the success rate and the mean and largest duration in simulated
time, the mean over the real robot's game's mix of kinds (35 slides, 6 hops, 7 captures, 1
castling: the figure to hold against its 7.33 s), the simulation's real-time factor on this machine, and writes everything (with the machine's
description) to ``benchmarks/results/moves.json``, rewritten after every move so an interrupted run
leaves what it finished.

Run: ``python benchmarks/moves.py --per-kind 5`` for a quick check.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import sys
import time
from collections import defaultdict
from pathlib import Path

import chess
import chess.pgn

KINDS = ("slide", "hop", "capture", "castling", "en_passant", "promotion")
REAL_ROBOT_MEAN_S = 7.33  # SPEC: the real robot's mean move duration, at its speed scale
#: SPEC: the real robot's game, 49 moves: 35 slides, 6 hops, 7 captures, 1 castling. The mean
#: over this mix of kinds is the twin's figure to compare with REAL_ROBOT_MEAN_S.
REAL_GAME_MIX = {"slide": 35, "hop": 6, "capture": 7, "castling": 1}
RESULTS = Path(__file__).resolve().parent / "results" / "moves.json"


def default_pgn() -> Path | None:
    """Return ``$CHESS_TWIN_DATA/fischer.pgn`` if the variable is set."""
    root = os.environ.get("CHESS_TWIN_DATA")
    return Path(root) / "fischer.pgn" if root else None


def collect_moves(pgn: Path, per_kind: int, seed: int, max_games: int | None) -> dict[str, list]:
    """Return up to ``per_kind`` (fen, uci) per kind, drawn at random from the games' moves."""
    from twin.core import movecode
    from twin.robot.move import move_kind

    found: dict[str, list[tuple[str, str]]] = defaultdict(list)
    with open(pgn, encoding="utf-8", errors="replace") as handle:
        games = 0
        while max_games is None or games < max_games:
            game = chess.pgn.read_game(handle)
            if game is None:
                break
            games += 1
            board = game.board()
            for move in game.mainline_moves():
                code = movecode.encode(board, move)
                found[move_kind(board, move, code)].append((board.fen(), move.uci()))
                board.push(move)
    rng = random.Random(seed)
    chosen = {}
    for kind in KINDS:
        pool = sorted(set(found.get(kind, [])))
        rng.shuffle(pool)
        chosen[kind] = pool[:per_kind]
    return chosen


def machine_info() -> dict:
    """Return a description of this machine and the software versions."""
    import mujoco

    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "load_average_at_start": load,
        "python": sys.version.split()[0],
        "mujoco": mujoco.__version__,
    }


def summarise(records: list[dict], speeds: list[float]) -> dict:
    """Return per speed and kind: count, success rate, mean and max duration."""
    out: dict = {}
    for speed in speeds:
        per_speed = {}
        rows = [r for r in records if r["speed"] == speed]
        for kind in KINDS + ("all",):
            sel = [r for r in rows if kind == "all" or r["kind"] == kind]
            if not sel:
                continue
            ok = [r for r in sel if r["success"]]
            durations = [r["duration_s"] for r in ok]
            per_speed[kind] = {
                "moves": len(sel),
                "success_rate": len(ok) / len(sel),
                "mean_duration_s": sum(durations) / len(durations) if durations else None,
                "max_duration_s": max(durations) if durations else None,
            }
        means = {k: per_speed[k]["mean_duration_s"] for k in REAL_GAME_MIX if k in per_speed}
        if len(means) == len(REAL_GAME_MIX) and None not in means.values():
            weight = sum(REAL_GAME_MIX.values())
            per_speed["real_game_mix_mean_duration_s"] = sum(
                REAL_GAME_MIX[k] * means[k] for k in means) / weight
        out[f"{speed:g}"] = per_speed
    sim = sum(r["duration_s"] for r in records)
    wall = sum(r["simulation_wall_s"] for r in records)
    out["real_time_factor"] = sim / wall if wall else None
    out["mean_planning_wall_s"] = (sum(r["planning_wall_s"] for r in records) / len(records)
                                   if records else None)
    return out


def run(args: argparse.Namespace) -> dict:
    """Run the benchmark and return the results (also written to ``args.out``)."""
    from twin.errors import TwinError
    from twin.robot.arm_planner import ArmPlanner
    from twin.robot.move import execute_move, summary
    from twin.robot.runner import MotionRunner
    from twin.scenes.builder import SceneConfig, build_scene

    pgn = Path(args.pgn) if args.pgn else default_pgn()
    if pgn is None or not pgn.is_file():
        raise SystemExit(f"no PGN: give --pgn PATH or set CHESS_TWIN_DATA (tried {pgn})")
    chosen = collect_moves(pgn, args.per_kind, args.seed, args.max_games)
    speeds = [float(s) for s in args.speeds.split(",")]
    results = {
        "benchmark": "moves", "pgn": str(pgn), "per_kind": args.per_kind, "seed": args.seed,
        "speeds": speeds, "real_robot_mean_s": REAL_ROBOT_MEAN_S, "machine": machine_info(),
        "available": {k: len(v) for k, v in chosen.items()}, "finished": False,
        "summary": {}, "moves": [],
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    planner = ArmPlanner()
    start = time.perf_counter()
    order = [(kind, fen, uci) for kind in KINDS for fen, uci in chosen[kind]]
    for index, (kind, fen, uci) in enumerate(order, 1):
        scene = build_scene(SceneConfig(fen=fen))
        for speed in speeds:
            runner = MotionRunner(scene, speed=speed, planner=planner)
            try:
                report = execute_move(runner, chess.Board(fen), uci)
                record = report.to_dict()
                line = summary(report)
            except TwinError as exc:
                record = {"fen": fen, "uci": uci, "kind": kind, "speed": speed, "success": False,
                          "duration_s": 0.0, "error": f"{type(exc).__name__}: {exc}",
                          "planning_wall_s": 0.0, "simulation_wall_s": 0.0}
                line = f"{uci} ({kind}) FAILED: {record['error']}"
            record["kind"] = kind
            compact = {k: record[k] for k in ("fen", "uci", "kind", "speed", "success",
                                              "duration_s", "error", "planning_wall_s",
                                              "simulation_wall_s")}
            if not record["success"]:
                compact["detail"] = {k: record.get(k) for k in ("steps", "verification",
                                                                "collisions")}
            compact["planned_collisions"] = len(record.get("collisions", []))
            results["moves"].append(compact)
            print(f"[{index}/{len(order)} {time.perf_counter() - start:.0f}s] {line}", flush=True)
        results["summary"] = summarise(results["moves"], speeds)
        out.write_text(json.dumps(results, indent=1))
    results["finished"] = True
    results["wall_s"] = time.perf_counter() - start
    out.write_text(json.dumps(results, indent=1))
    return results


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments, run, print the summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pgn", default=None, help="PGN file (default $CHESS_TWIN_DATA/fischer.pgn)")
    parser.add_argument("--per-kind", type=int, default=50, help="moves per kind (default 50)")
    parser.add_argument("--speeds", default="0.6,1.0", help="comma-separated speed scales")
    parser.add_argument("--seed", type=int, default=0, help="seed of the move selection")
    parser.add_argument("--max-games", type=int, default=None, help="read at most this many games")
    parser.add_argument("--out", default=str(RESULTS), help="JSON file to write")
    args = parser.parse_args(argv)
    results = run(args)
    print(json.dumps(results["summary"], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
