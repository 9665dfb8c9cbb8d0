"""Benchmark: whole games of ``twin play``, the robot against the simulated human, several seeds.

Each seed's game runs as its own process (``python -m twin.cli play --plies N --seed S
--perception P --out DIR/seed_S ...``, its output in ``DIR/seed_S.log``, ``OMP_NUM_THREADS=1``),
``--parallel K`` of them at once. The run is resumable: a seed whose folder holds a
``summary.json`` is not played again (its records are read), one holding a ``game.json`` but no
summary (a killed game) is continued with ``--resume``, and a finished game shorter than
``--plies`` that neither halted nor ended is extended with ``--resume``. A game's ``wall_s`` is
the benchmark's wall seconds playing it, the runs recorded in ``--out`` added up (a run killed
before it wrote ``--out`` is not counted; ``wall_s_logged`` is the sum of the plies' own).
Options for ``twin play`` that the benchmark does not set go through ``--extra='--belief truth
--models DIR'`` (one string).

``benchmarks/results/game.json`` (``--out``) holds the machine, the commit, the command and the
settings; ``games``, one entry per seed (its summary, the run's wall seconds, the halt's reason,
whether it reached ``--plies``, the wall seconds per ply, the simulated game time); at top level
the **recorded full game** (:func:`recorded_game`) with its ``plies``,
``undetected_perception_errors``, ``perception`` and ``seed``; ``move_mix`` (:func:`move_mix`,
the paper's exclusive categories), ``timings`` and ``game_time`` beside the real robot's
(SPEC, "Measured on the real robot"), and ``targets`` per seed (:func:`targets`).

Run: ``python benchmarks/game.py --seeds 0,1,2 --plies 80`` (hours on 2 cores); a quick check:
``python benchmarks/game.py --perception oracle --plies 4 --seeds 0 --depth 4 --games-dir
/tmp/gb --out /tmp/gb/game.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "game.json"
GAMES_DIR = Path("/tmp/twin-game-bench")
CATEGORIES = ("captures", "castling", "hops", "slides")
#: The real robot's game (SPEC, "Measured on the real robot").
PAPER = {"plies": 97, "result": "1/2-1/2", "robot_moves": 49,
         "move_mix": {"captures": 7, "castling": 1, "hops": 6, "slides": 35},
         "robot_move_s": 7.33, "capture_move_s": 6.24, "detection_s": "< 1",
         "evaluation_s": "about 1", "search_s": "about 5 (depth 20, 10 threads)"}
#: Seconds of robot time per robot move in the real game, from the SPEC's per-move figures:
#: the move, the detection (< 1 s, taken as 1), the evaluation and the search.
PAPER_PER_MOVE_S = 7.33 + 1 + 1 + 5
MIX_MAPPING = ("each robot move in exactly one category, the first that applies: captures (the "
               "capture flag: en passant and capturing promotions included), castling, hops "
               "(the move code's hop flag, so a non-capturing promotion is a hop or a slide), "
               "slides (the rest); en passant and promotions are also counted on their own")


class BenchError(Exception):
    """A bad option or a games folder that cannot be used: one line, exit status 2."""


# ---- the pure parts --------------------------------------------------------------------------

def mix_category(move: dict) -> str:
    """Return the paper's exclusive category of one robot move (a log record's ``move``)."""
    if move.get("capture"):
        return "captures"
    kind = move.get("kind")
    if kind == "castling":
        return "castling"
    code = str(move.get("code") or "")
    flags = code[-5:]
    if len(code) >= 9 and set(flags) <= {"0", "1"}:
        return "hops" if flags[0] == "1" else "slides"
    return "hops" if kind == "hop" else "slides"


def _fractions(counts: dict, total: int) -> dict:
    return {k: round(counts[k] / total, 3) if total else None for k in CATEGORIES}


def move_mix(records: list[dict]) -> dict:
    """Return the robot moves' mix (all games' log records) beside the paper's game."""
    robot = [r["move"] for r in records if r.get("side_kind") == "robot"]
    counts = {k: 0 for k in CATEGORIES}
    for move in robot:
        counts[mix_category(move)] += 1
    n, paper = len(robot), PAPER["move_mix"]
    return {"mapping": MIX_MAPPING, "robot_moves": n, "counts": counts,
            "per_49": {k: round(49 * counts[k] / n, 1) if n else None for k in CATEGORIES},
            "fractions": _fractions(counts, n),
            "en_passant": sum(1 for m in robot if m.get("kind") == "en_passant"),
            "promotions": sum(1 for m in robot if m.get("kind") == "promotion"),
            "paper": {"robot_moves": 49, "counts": dict(paper),
                      "fractions": _fractions(paper, 49)}}


def folder_state(folder: Path, plies: int) -> str:
    """Return what to do with one seed's game folder: ``done``, ``resume`` or ``new``.

    ``done``: a ``summary.json`` of a game that halted, ended or reached ``plies``, or a log
    whose last ply halted (a kill before the summary was written: a halted game cannot resume).
    ``resume``: a ``game.json`` without a summary (killed), or a summary of a game that stopped
    short of ``plies`` without halting or ending. ``new``: no game yet.
    """
    if not (folder / "game.json").is_file():
        return "new"
    summary = _read_json(folder / "summary.json")
    if summary is not None:
        short = (summary.get("plies", 0) < plies and not summary.get("halted")
                 and summary.get("result", "*") == "*")
        return "resume" if short else "done"
    records = read_log(folder)
    return "done" if records and records[-1].get("halt") else "resume"


def check_settings(folder: Path, wanted: dict) -> None:
    """Raise :class:`BenchError` when the game in ``folder`` was started with other settings."""
    saved = _read_json(folder / "game.json") or {}
    for key, value in wanted.items():
        if saved.get(key) != value:
            raise BenchError(f"{folder} holds a game played with {key}={saved.get(key)!r}, "
                             f"not {value!r}: give another --games-dir")


def recorded_game(games: list[dict], plies: int) -> dict | None:
    """Return the game to record: of those that played ``plies`` plies without a halt, one
    whose grasps all held first, then the longest (the lowest seed among equals); else the
    longest game (one without a halt first); None: none."""
    played = [g for g in games if g.get("plies") is not None]
    full = [g for g in played if g["plies"] >= plies and not g.get("halted")]
    pool = full or played
    if not pool:
        return None

    def held(g: dict) -> bool:
        return g.get("grasps") is not None and g.get("grasps_ok") == g.get("grasps")

    return min(pool, key=lambda g: (not held(g) if full else False, -g["plies"],
                                    bool(g.get("halted")), g["seed"]))


def targets(game: dict, plies: int) -> dict:
    """Return the issue's targets for one game: plies reached, no undetected error, grasps ok."""
    checks = {"plies_reached": (game.get("plies") or 0) >= plies and not game.get("halted"),
              "zero_undetected_perception_errors": game.get("undetected_perception_errors") == 0,
              "grasps_all_ok": game.get("grasps") is not None
                               and game.get("grasps_ok") == game.get("grasps")}
    checks["met"] = all(checks.values())
    return checks


def timings(pooled: dict) -> dict:
    """Return the twin's timings (a summary of all games' records) beside the paper's."""
    return {"note": "the twin's detection, evaluation and search are wall seconds on this "
                    "machine (Stockfish on one thread); the robot and capture moves are "
                    "simulated seconds (what the arm would take), start pose to start pose",
            **{key: {"twin": pooled.get(key), "paper": PAPER[key]}
               for key in ("robot_move_s", "capture_move_s", "detection_s", "evaluation_s",
                           "search_s")},
            "wall_s_per_ply": {"twin": pooled.get("wall_s_per_ply"), "paper": None}}


def game_time(games: list[dict]) -> dict:
    """Return the twin's simulated seconds per game and per ply beside the real game's estimate."""
    played = [g for g in games if g.get("plies")]
    plies = sum(g["plies"] for g in played)
    simulated = sum(g.get("simulated_s") or 0.0 for g in played)
    real = round(PAPER["robot_moves"] * PAPER_PER_MOVE_S, 1)
    return {"twin": {"per_game_s": {str(g["seed"]): g.get("simulated_s") for g in played},
                     "per_ply_s": round(simulated / plies, 3) if plies else None,
                     "per_robot_move_s": _ratio(simulated, sum(g.get("robot_moves") or 0
                                                               for g in played))},
            "paper_estimate": {"game_s": real, "plies": PAPER["plies"],
                               "per_ply_s": round(real / PAPER["plies"], 3),
                               "per_robot_move_s": PAPER_PER_MOVE_S},
            "note": "the real game's time is an estimate from the SPEC's per-move figures, "
                    "49 x (7.33 move + 1 detection + 1 evaluation + 5 search) s, the human's "
                    "thinking time not included; the twin's is the simulated time of its "
                    "physics (the moves, gestures and settling), its thinking not included"}


def _ratio(a: float, b: float) -> float | None:
    return round(a / b, 3) if b else None


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def read_log(folder: Path) -> list[dict]:
    """Return a game's complete log records (a torn last line is left out)."""
    records = []
    try:
        lines = (folder / "log.jsonl").read_text().splitlines(keepends=True)
    except OSError:
        return records
    for line in lines:
        try:
            records.append(json.loads(line))
        except ValueError:
            break
        if not line.endswith("\n"):
            records.pop()
            break
    return records


def game_entry(seed: int, folder: Path, plies: int, run: dict) -> dict:
    """Return one seed's entry: the summary's fields (made from the log if there is none), the
    run's facts, whether it reached ``plies``, its wall seconds per ply and simulated time."""
    summary = _read_json(folder / "summary.json")
    records = read_log(folder)
    if summary is None and records:
        from twin.game.record import summarize

        settings = _read_json(folder / "game.json") or {}
        summary = summarize(records, settings, "*", records[-1].get("halt"))
    entry = {**(summary or {"plies": None, "halted": None}), "seed": seed, **run}
    entry.pop("paper", None)
    entry["reached_plies"] = bool(summary) and entry["plies"] >= plies and not entry["halted"]
    entry["simulated_s_per_ply"] = _ratio(entry.get("simulated_s") or 0.0, entry["plies"] or 0)
    entry["wall_s_logged"] = round(sum(r["timing"].get("wall_s", 0.0) for r in records), 1)
    return entry


# ---- running the games -------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit status 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seeds must be a comma list of integers, got {text!r}")
    if not seeds or min(seeds) < 0 or len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f"--seeds must be distinct non-negative integers, "
                                         f"got {text!r}")
    return seeds


def _positive(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return int(text)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = _Parser(prog="benchmarks/game.py", description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=_seeds, default=[0, 1, 2], help="comma list (0,1,2)")
    parser.add_argument("--plies", type=_positive, default=80, help="plies a game (80)")
    parser.add_argument("--perception", choices=("models", "oracle"), default="models")
    parser.add_argument("--depth", type=_positive, default=None,
                        help="the robot's search depth (default: twin play's)")
    parser.add_argument("--human-elo", type=_positive, default=None,
                        help="the simulated human's Elo (default: twin play's)")
    parser.add_argument("--parallel", type=_positive, default=1, help="games at once (1)")
    parser.add_argument("--games-dir", type=Path, default=GAMES_DIR,
                        help=f"where each seed's game folder goes, DIR/seed_S ({GAMES_DIR})")
    parser.add_argument("--out", type=Path, default=RESULTS, help="the results' JSON")
    parser.add_argument("--extra", default="",
                        help="more twin play options, one string ('--belief truth --models D')")
    args = parser.parse_args(argv)
    try:
        args.extra = shlex.split(args.extra)
    except ValueError as error:
        parser.error(f"--extra: {error}")
    owned = {"--plies", "--seed", "--perception", "--out", "--resume", "--depth", "--human-elo"}
    clash = sorted(owned.intersection(a.split("=")[0] for a in args.extra))
    if clash:
        parser.error(f"--extra must not set {', '.join(clash)} (the benchmark's own options)")
    return args


def play_command(args: argparse.Namespace, seed: int, folder: Path, resume: bool) -> list[str]:
    """Return the ``twin play`` command line of one seed's game."""
    command = [sys.executable, "-m", "twin.cli", "play", "--plies", str(args.plies),
               "--seed", str(seed), "--perception", args.perception, "--out", str(folder)]
    if args.depth is not None:
        command += ["--depth", str(args.depth)]
    if args.human_elo is not None:
        command += ["--human-elo", str(args.human_elo)]
    return command + args.extra + (["--resume"] if resume else [])


def _last_line(path: Path) -> str:
    try:
        lines = [line for line in path.read_text().splitlines() if line.strip()]
    except OSError:
        return ""
    return lines[-1] if lines else ""


def run_games(args: argparse.Namespace, states: dict[int, str]) -> dict[int, dict]:
    """Play the seeds that are not done, ``--parallel`` at once; return each seed's run facts."""
    runs = {s: {"state": states[s], "wall_s": 0.0, "returncode": None, "error": None}
            for s in states}
    waiting = [s for s in states if states[s] != "done"]
    for seed in states:
        if states[seed] == "done":
            print(f"seed {seed}: done already, read from {args.games_dir / f'seed_{seed}'}")
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": os.pathsep.join(
        filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    env.setdefault("MUJOCO_GL", "egl")
    active: dict[int, tuple[subprocess.Popen, float, object]] = {}
    try:
        _loop(args, states, runs, waiting, active, env)
    finally:  # an interrupted benchmark leaves no game running (each resumes next time)
        for process, _, log in active.values():
            process.terminate()
            process.wait()
            log.close()
    return runs


def _loop(args, states, runs, waiting, active, env) -> None:
    """Start the waiting games while fewer than ``--parallel`` run; collect the finished."""
    while waiting or active:
        while waiting and len(active) < args.parallel:
            seed = waiting.pop(0)
            folder = args.games_dir / f"seed_{seed}"
            log = open(args.games_dir / f"seed_{seed}.log", "a")
            command = play_command(args, seed, folder, states[seed] == "resume")
            log.write(f"$ {shlex.join(command)}\n")
            log.flush()
            active[seed] = (subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                             cwd=ROOT, env=env), time.perf_counter(), log)
            verb = "resumed" if states[seed] == "resume" else "started"
            print(f"seed {seed}: {verb}", flush=True)
        time.sleep(0.5)
        for seed, (process, start, log) in list(active.items()):
            if process.poll() is None:
                continue
            log.close()
            del active[seed]
            runs[seed].update(wall_s=round(time.perf_counter() - start, 1),
                              returncode=process.returncode)
            summary = _read_json(args.games_dir / f"seed_{seed}" / "summary.json") or {}
            if process.returncode not in (0, 1) or not summary:
                runs[seed]["error"] = _last_line(args.games_dir / f"seed_{seed}.log")
                print(f"seed {seed}: failed (exit {process.returncode}) after "
                      f"{runs[seed]['wall_s']} s: {runs[seed]['error']}", flush=True)
            else:
                halt = f", halted: {summary['halted']}" if summary.get("halted") else ""
                print(f"seed {seed}: finished, {summary.get('plies')} plies, result "
                      f"{summary.get('result')}{halt}, {runs[seed]['wall_s']} s", flush=True)


def results(args: argparse.Namespace, runs: dict[int, dict], argv: list[str]) -> dict:
    """Return the benchmark's JSON from the seeds' game folders and runs."""
    from twin.game.record import summarize
    from twin.machine import machine_info

    games, records = [], []
    for seed, run in runs.items():
        folder = args.games_dir / f"seed_{seed}"
        entry = game_entry(seed, folder, args.plies, run)
        entry["targets"] = targets(entry, args.plies)
        games.append(entry)
        records += read_log(folder)
    pooled = summarize(records, {"perception": args.perception}, "*", None) if records else {}
    chosen = recorded_game(games, args.plies)
    top = {k: chosen.get(k) if chosen else None
           for k in ("seed", "plies", "undetected_perception_errors", "perception", "halted",
                     "result", "grasps", "grasps_ok")}
    return {"benchmark": "game", "machine": machine_info(), "commit": args.commit,
            "command": shlex.join([sys.executable, "benchmarks/game.py", *argv]),
            "settings": {"seeds": args.seeds, "plies": args.plies,
                         "perception": args.perception, "depth": args.depth,
                         "human_elo": args.human_elo, "parallel": args.parallel,
                         "games_dir": str(args.games_dir), "extra": args.extra},
            **top, "recorded_game": "the longest game that played --plies plies without a halt "
                                    "(else the longest game)",
            "games": games, "move_mix": move_mix(records), "timings": timings(pooled),
            "game_time": game_time(games),
            "targets": {"per_seed": {str(g["seed"]): g["targets"] for g in games},
                        "all_met": bool(games) and all(g["targets"]["met"] for g in games)}}


def print_table(data: dict) -> None:
    """Print the games, the move mix and the timings as a readable table."""
    print(f"\n{'seed':>4} {'plies':>5} {'result':>7} {'undet':>5} {'grasps':>7} {'wall/ply':>8} "
          f"{'sim s':>7} {'run s':>7}  end")
    for g in data["games"]:
        grasps = f"{g.get('grasps_ok')}/{g.get('grasps')}" if g.get("grasps") is not None else "-"
        end = g.get("error") or (f"halt: {g['halted']}" if g.get("halted") else "ok")
        print(f"{g['seed']:>4} {str(g.get('plies')):>5} {str(g.get('result', '-')):>7} "
              f"{str(g.get('undetected_perception_errors', '-')):>5} {grasps:>7} "
              f"{str(g.get('wall_s_per_ply', '-')):>8} {str(g.get('simulated_s', '-')):>7} "
              f"{g['wall_s']:>7}  {end[:70]}")
    mix = data["move_mix"]
    print(f"\nmove mix of {mix['robot_moves']} robot moves (per 49; the paper's game):")
    for k in CATEGORIES:
        print(f"  {k:<9} {mix['counts'][k]:>4} ({mix['per_49'][k]}; {mix['paper']['counts'][k]})")
    print(f"  en passant {mix['en_passant']}, promotions {mix['promotions']}")
    print("\ntimings, twin vs paper:")
    for k, v in data["timings"].items():
        if isinstance(v, dict):
            print(f"  {k:<15} {str(v['twin']):>8}   {v['paper']}")
    t = data["game_time"]
    print(f"\nsimulated s per ply {t['twin']['per_ply_s']} vs the real game's estimated "
          f"{t['paper_estimate']['per_ply_s']} ({t['paper_estimate']['game_s']} s / 97 plies)")
    print(f"recorded game: seed {data['seed']}, {data['plies']} plies, "
          f"{data['undetected_perception_errors']} undetected errors; targets all met: "
          f"{data['targets']['all_met']}")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    from twin.machine import commit

    args.commit = commit()  # the checkout the games start from, not the one the JSON is written at
    try:
        args.games_dir.mkdir(parents=True, exist_ok=True)
        states = {}
        for seed in args.seeds:
            folder = args.games_dir / f"seed_{seed}"
            states[seed] = folder_state(folder, args.plies)
            if states[seed] != "new":
                check_settings(folder, {"seed": seed, "perception": args.perception,
                                        "depth": args.depth, **({"human_elo": args.human_elo}
                                                                if args.human_elo else {})})
    except (BenchError, OSError) as error:
        print(f"benchmarks/game.py: error: {error}", file=sys.stderr)
        return 2
    main_thread = threading.current_thread() is threading.main_thread()
    if main_thread:  # a SIGTERM ends the games too (run_games's `finally`)
        previous = signal.signal(signal.SIGTERM, lambda *_: sys.exit(128 + signal.SIGTERM))
    try:
        runs = run_games(args, states)
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
    prior = {g.get("seed"): g for g in (_read_json(args.out) or {}).get("games", [])}
    for seed, run in runs.items():  # the wall seconds of earlier runs of the same game
        if run["state"] != "new" and isinstance(prior.get(seed, {}).get("wall_s"), (int, float)):
            run["wall_s"] = round(run["wall_s"] + prior[seed]["wall_s"], 1)
    data = results(args, runs, argv)
    if not any(g.get("plies") for g in data["games"]):  # keep a good result from being replaced
        print(f"benchmarks/game.py: error: no game played a ply; {args.out} left as it was",
              file=sys.stderr)
        return 1
    from twin.files import write_json_atomic

    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_json_atomic(args.out, data)
    print_table(data)
    print(f"\nwrote {args.out}")
    return 1 if any(run["error"] for run in runs.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
