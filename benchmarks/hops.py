"""Benchmark: how often a move hops under the real robot's rule and under the twin's, in real games.

Replays the games of PGN files (python-chess only: no physics, no rendering) and sorts every
move into the real robot's four exclusive categories (SPEC, "Measured on the real robot": 49
robot moves = 7 captures + 6 hops + 1 castling + 35 slides) under two rules:

* ``spec``: the real robot's rule (SPEC, "Motion"): a knight hops when a square of its L-path is
  occupied (:func:`twin.core.hop.knight_path_squares`); every other piece slides.
* ``twin``: the twin's rule, :func:`twin.core.hop.needs_hop` (the move code's hop flag): the
  closed gripper's sweep for every piece, OR-ed with the knight rule.

The categories are exclusive, the most specific first, as :func:`twin.robot.move.move_kind` and
the paper count them: castling; capture (en passant and a promotion with capture included, and a
capturing knight that hops too: the real game's 6 hops and 7 captures are disjoint); promotion
without capture (a reserve piece is set down: neither a slide nor a hop; a fifth, rare column);
then hop or slide by the rule. So the rules differ only on the hop / slide split.

It reports the fractions for both sides and for each colour, overall and by phase (plies 1-20,
21-60, 61+); for the moves that hop under the twin's rule only: the moving piece, the direction
of the slide, the number of obstacles, each obstacle's piece and the distance of its square's
centre from the slide's path; and the expected counts in a game of the real robot's length (the
first 97 plies of the games that long, White's 49 moves as the robot's); and the twin's hop
share with smaller sweep radii (the bare pieces' bases, half a square). Writes
``benchmarks/results/hops.json`` (machine, command line, PGN files with SHA-256, all counts).

Run: ``python benchmarks/hops.py`` (300 games of Adams) or
``python benchmarks/hops.py --pgn /work/shared/data/fischer.pgn --games 827``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from collections import Counter
from pathlib import Path

import chess
import chess.pgn

from twin.board_geometry import square_centre_board
from twin.core import hop
from twin.files import sha256_file
from twin.machine import machine_info

DEFAULT_PGN = Path("/work/shared/data/adams.pgn")
DEFAULT_GAMES = 300
RESULTS = Path(__file__).resolve().parent / "results" / "hops.json"
RULES = ("spec", "twin")
CATEGORIES = ("capture", "castling", "hop", "slide", "promotion")
SIDES = ("all", "white", "black")
PHASES = (("1-20", 1, 20), ("21-60", 21, 60), ("61+", 61, None))
#: SPEC: the real robot's game, 97 plies, the robot's 49 moves (it moved first, so White's).
REAL_GAME = {"plies": 97, "robot_moves": 49, "capture": 7, "hop": 6, "castling": 1, "slide": 35}
#: Other sweep radii (m) the twin's rule is also counted with: the bare pieces' bases (0: the
#: sweep is the moving piece's own base radius) and half a square.
SENSITIVITY = (0.0, 0.025)


class UsageError(Exception):
    """A bad command line: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line."""

    def error(self, message: str):  # noqa: D401 - argparse's signature
        raise UsageError(message)


def spec_hops(board: chess.Board, move: chess.Move) -> bool:
    """Return whether the real robot's rule hops a move.

    A knight hops when a square of its L-path is occupied; castling's rook hops; nothing else.
    """
    if board.is_castling(move):
        return True
    if board.piece_type_at(move.from_square) != chess.KNIGHT:
        return False
    return any(board.piece_at(sq) for sq in hop.knight_path_squares(move.from_square,
                                                                    move.to_square))


def category(board: chess.Board, move: chess.Move, hops: bool) -> str:
    """Return the exclusive category of a legal move given its hop decision (see the docstring)."""
    if board.is_castling(move):
        return "castling"
    if board.is_capture(move):
        return "capture"
    if move.promotion is not None:
        return "promotion"
    return "hop" if hops else "slide"


def classify(board: chess.Board, move: chess.Move, rule: str) -> str:
    """Return the category of a legal move under a rule, ``"spec"`` or ``"twin"``.

    Raises:
        ValueError: An unknown rule.
        twin.errors.IllegalMoveError: The move is not legal (twin rule).
    """
    if rule == "spec":
        return category(board, move, spec_hops(board, move))
    if rule == "twin":
        return category(board, move, hop.needs_hop(board, move))
    raise ValueError(f"unknown rule {rule!r}; expected one of {', '.join(RULES)}")


def distance_mm(source: chess.Square, target: chess.Square, square: chess.Square) -> float:
    """Return the distance of a square's centre from the line of a slide source -> target, mm."""
    (ax, ay), (bx, by) = square_centre_board(source), square_centre_board(target)
    px, py = square_centre_board(square)
    return 1000 * abs((px - ax) * (by - ay) - (py - ay) * (bx - ax)) / math.hypot(bx - ax, by - ay)


def direction(source: chess.Square, target: chess.Square) -> str:
    """Return ``diagonal``, ``orthogonal`` or ``knight`` for a slide, with its length in squares."""
    dx = abs(chess.square_file(target) - chess.square_file(source))
    dy = abs(chess.square_rank(target) - chess.square_rank(source))
    if dx == dy:
        return f"diagonal x{dx}"
    if dx == 0 or dy == 0:
        return f"orthogonal x{dx + dy}"
    return "knight"


def phase_of(ply: int) -> str:
    """Return the name of the phase a ply (1 = White's first move) belongs to."""
    return next(name for name, first, last in PHASES
                if ply >= first and (last is None or ply <= last))


def empty_counts() -> dict:
    """Return {side: {phase: {rule: {category: 0}}}} for the sides, phases and ``game``."""
    phases = [name for name, _, _ in PHASES] + ["game"]
    return {side: {phase: {rule: dict.fromkeys(CATEGORIES, 0) for rule in RULES}
                   for phase in phases} for side in SIDES}


def replay(pgns: list[Path], games: int) -> dict:
    """Replay the first ``games`` games of each PGN file and return every count (JSON-ready)."""
    counts = empty_counts()
    hop_flag = {rule: Counter() for rule in RULES}  # any category: does the piece hop at all
    only_twin = {"piece": Counter(), "direction": Counter(), "obstacles": Counter(),
                 "obstacle": Counter(), "san": Counter(), "side": Counter()}
    real_length = {side: {rule: [] for rule in RULES} for side in ("white", "black")}
    sweeps = {f"{1000 * c:.1f} mm": Counter() for c in SENSITIVITY}
    read = Counter()
    for pgn in pgns:
        with open(pgn, encoding="utf-8", errors="replace") as handle:
            while read[str(pgn)] < games:
                game = chess.pgn.read_game(handle)
                if game is None:
                    break
                read[str(pgn)] += 1
                board = game.board()
                window = {side: {rule: Counter() for rule in RULES} for side in real_length}
                plies = 0
                for ply, move in enumerate(game.mainline_moves(), start=1):
                    side = "white" if board.turn == chess.WHITE else "black"
                    hops = {"spec": spec_hops(board, move), "twin": hop.needs_hop(board, move)}
                    kinds = {rule: category(board, move, hops[rule]) for rule in RULES}
                    for rule, kind in kinds.items():
                        for s in ("all", side):
                            for phase in (phase_of(ply), "game"):
                                counts[s][phase][rule][kind] += 1
                        hop_flag[rule][side] += hops[rule]
                        if ply <= REAL_GAME["plies"]:
                            window[side][rule][kind] += 1
                    if kinds["twin"] == "hop":  # a smaller sweep hops a subset of these
                        for clearance, name in zip(SENSITIVITY, sweeps):
                            if hop.needs_hop(board, move, clearance=clearance):
                                sweeps[name][phase_of(ply)] += 1
                                sweeps[name]["game"] += 1
                    if kinds == {"spec": "slide", "twin": "hop"}:
                        _explain(board, move, side, only_twin)
                    board.push(move)
                    plies = ply
                if plies >= REAL_GAME["plies"]:
                    for side, by_rule in window.items():
                        for rule in RULES:
                            real_length[side][rule].append(dict(by_rule[rule]))
    return {"games_read": dict(read), "counts": counts,
            "opening_share": {side: opening_share(counts, side) for side in SIDES},
            "hop_flag_any_category": {rule: dict(c) for rule, c in hop_flag.items()},
            "twin_hops_at_other_clearances": {name: dict(c) for name, c in sweeps.items()},
            "twin_only_hops": {key: _sorted(c) for key, c in only_twin.items()},
            "real_game_length": _real_length_summary(real_length)}


def _explain(board: chess.Board, move: chess.Move, side: str, only_twin: dict) -> None:
    """Count why the twin hops a move that the real robot's rule slides."""
    obstacles = hop.path_obstacles(board, move)
    only_twin["side"][side] += 1
    only_twin["piece"][chess.piece_name(board.piece_type_at(move.from_square))] += 1
    only_twin["direction"][direction(move.from_square, move.to_square)] += 1
    only_twin["obstacles"][str(len(obstacles))] += 1
    only_twin["san"][board.san(move)] += 1
    for sq in obstacles:
        name = chess.piece_name(board.piece_type_at(sq))
        distance = distance_mm(move.from_square, move.to_square, sq)
        only_twin["obstacle"][f"{name} at {distance:.1f} mm"] += 1


def _sorted(counter: Counter) -> dict:
    """Return a counter as a dict, most common first."""
    return dict(counter.most_common())


def _real_length_summary(real_length: dict) -> dict:
    """Return the mean counts and the hop-count spread over the games' first 97 plies."""
    summary = {}
    for side, by_rule in real_length.items():
        summary[side] = {"games": len(by_rule["spec"])}
        for rule, games in by_rule.items():
            if not games:
                continue
            hops = sorted(g.get("hop", 0) for g in games)
            deciles = statistics.quantiles(hops, n=10) if len(hops) > 1 else [hops[0]] * 9
            summary[side][rule] = {
                "mean": {k: round(sum(g.get(k, 0) for g in games) / len(games), 2)
                         for k in CATEGORIES},
                "hops_p10_median_p90": [deciles[0], statistics.median(hops), deciles[-1]],
                "hops_min_max": [hops[0], hops[-1]],
                "share_of_games_with_at_most_6_hops": round(
                    sum(h <= REAL_GAME["hop"] for h in hops) / len(hops), 3)}
    return summary


def percent(part: float, whole: float) -> str:
    """Return ``part / whole`` as a percentage with one decimal, or ``-`` when whole is 0."""
    return f"{100 * part / whole:.1f} %" if whole else "-"


def opening_share(counts: dict, side: str) -> dict:
    """Return the twin-only hops of a side in plies 1-20 and over whole games, and their ratio.

    The twin's rule hops every move the real robot's rule hops (it ORs the knight rule), so the
    twin-only hops of a phase are its twin hops minus its spec hops.
    """
    def gap(phase: str) -> int:
        return counts[side][phase]["twin"]["hop"] - counts[side][phase]["spec"]["hop"]

    opening, game = gap(PHASES[0][0]), gap("game")
    moves = [sum(counts[side][phase]["spec"].values()) for phase in (PHASES[0][0], "game")]
    return {"twin_only_hops_opening": opening, "twin_only_hops_game": game,
            "share_of_twin_only_hops_in_opening": round(opening / game, 3) if game else None,
            "share_of_moves_in_opening": round(moves[0] / moves[1], 3) if moves[1] else None}


def report(results: dict) -> str:
    """Return the readable tables of a run."""
    counts = results["counts"]
    lines = ["Hop share of all moves (the hop category), real robot's game: "
             f"{percent(REAL_GAME['hop'], REAL_GAME['robot_moves'])} (6/49)",
             f"{'side':6} {'phase':6} {'moves':>7} {'spec hop':>9} {'twin hop':>9} {'gap':>7} "
             f"{'capture':>8} {'castling':>8} {'spec slide':>10} {'twin slide':>10}"]
    for side in SIDES:
        for phase in [name for name, _, _ in PHASES] + ["game"]:
            spec, twin = counts[side][phase]["spec"], counts[side][phase]["twin"]
            n = sum(spec.values())
            gap = f"{100 * (twin['hop'] - spec['hop']) / n:.1f} pp" if n else "-"
            lines.append(f"{side:6} {phase:6} {n:7d} {percent(spec['hop'], n):>9} "
                         f"{percent(twin['hop'], n):>9} {gap:>7} {percent(spec['capture'], n):>8} "
                         f"{percent(spec['castling'], n):>8} {percent(spec['slide'], n):>10} "
                         f"{percent(twin['slide'], n):>10}")
    for side in SIDES:
        share = results["opening_share"][side]
        lines.append(f"{side}: plies 1-20 hold {share['twin_only_hops_opening']} of the "
                     f"{share['twin_only_hops_game']} twin-only hops "
                     f"({percent(share['twin_only_hops_opening'], share['twin_only_hops_game'])}) "
                     f"and {100 * (share['share_of_moves_in_opening'] or 0):.1f} % of the moves")
    flags = results["hop_flag_any_category"]
    n = sum(counts["all"]["game"]["spec"].values())
    spec_flags, twin_flags = (sum(flags[rule].values()) for rule in RULES)
    lines.append("hop flag set on any move (captures and castling included): "
                 f"spec {percent(spec_flags, n)}, twin {percent(twin_flags, n)}")
    phases = [name for name, _, _ in PHASES] + ["game"]
    sizes = {phase: sum(counts["all"][phase]["spec"].values()) for phase in phases}
    lines.append("twin hop share (all moves) by sweep radius: " + "; ".join(
        f"{name}: " + ", ".join(f"{phase} {percent(hops.get(phase, 0), sizes[phase])}"
                                for phase in phases)
        for name, hops in results["twin_hops_at_other_clearances"].items()))
    only = results["twin_only_hops"]
    total = sum(only["piece"].values())
    lines.append(f"\nMoves that hop under the twin's rule only: {total}")
    for key in ("piece", "direction", "obstacles", "obstacle", "san"):
        whole = sum(only[key].values())  # obstacles: per obstacle, the others: per move
        top = ", ".join(f"{k} {percent(v, whole)}" for k, v in list(only[key].items())[:10])
        lines.append(f"  by {key}: {top}")
    lines += ["\nA game of the real robot's length (first 97 plies of the games that long), "
              "mean counts:",
              f"{'side':6} {'rule':5} {'games':>5} {'capture':>8} {'castling':>8} {'hop':>6} "
              f"{'slide':>6} {'hops p10/median/p90':>20} {'<= 6 hops':>9}",
              f"{'robot':6} {'real':5} {1:5d} {REAL_GAME['capture']:8d} "
              f"{REAL_GAME['castling']:8d} {REAL_GAME['hop']:6d} {REAL_GAME['slide']:6d}"]
    for side, summary in results["real_game_length"].items():
        for rule in RULES:
            if rule not in summary:
                continue
            mean, spread = summary[rule]["mean"], summary[rule]["hops_p10_median_p90"]
            lines.append(f"{side:6} {rule:5} {summary['games']:5d} {mean['capture']:8.2f} "
                         f"{mean['castling']:8.2f} {mean['hop']:6.2f} {mean['slide']:6.2f} "
                         f"{'/'.join(f'{x:g}' for x in spread):>20} "
                         f"{100 * summary[rule]['share_of_games_with_at_most_6_hops']:8.0f} %")
    return "\n".join(lines)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Parse and check the command line.

    Raises:
        UsageError: A bad option, a missing PGN file or fewer than one game.
    """
    parser = _Parser(description=__doc__.splitlines()[0])
    parser.add_argument("--pgn", action="append", type=Path,
                        help=f"PGN file, repeatable (default {DEFAULT_PGN})")
    parser.add_argument("--games", type=int, default=DEFAULT_GAMES,
                        help=f"the first N games of each file (default {DEFAULT_GAMES})")
    parser.add_argument("--out", type=Path, default=RESULTS, help="JSON file to write")
    args = parser.parse_args(argv)
    args.pgn = args.pgn or [DEFAULT_PGN]
    if args.games < 1:
        raise UsageError(f"--games must be at least 1, not {args.games}")
    for pgn in args.pgn:
        if not pgn.is_file():
            raise UsageError(f"PGN file {pgn} not found")
    return args


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, print its tables and write the JSON; 2 on a bad command line."""
    try:
        args = parse_args(argv)
    except UsageError as exc:
        print(f"hops.py: error: {exc}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    results = replay(args.pgn, args.games)
    wall = time.perf_counter() - start
    command = sys.argv if argv is None else ["hops.py", *argv]
    results = {"machine": machine_info(), "command": command,
               "pgn": [{"file": str(p), "sha256": sha256_file(p)} for p in args.pgn],
               "games_per_file": args.games, "clearance_m": hop.DEFAULT_CLEARANCE,
               "real_game": REAL_GAME, "wall_s": round(wall, 2), **results}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(report(results))
    print(f"\n{sum(results['games_read'].values())} games in {wall:.1f} s; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
