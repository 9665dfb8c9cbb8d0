"""``benchmarks/hops.py``: the real robot's hop rule against the twin's, on crafted positions."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import chess
import pytest

ROOT = Path(__file__).resolve().parents[1]
_SPEC = importlib.util.spec_from_file_location("hops_benchmark", ROOT / "benchmarks" / "hops.py")
hops = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(hops)

LONE_KNIGHT = "4k3/8/8/8/8/8/8/4K1N1 w - - 0 1"  # g1-f3's L-paths (g2, g3, f1, f2) are empty


def both(board: chess.Board, san: str) -> tuple[str, str]:
    """Return the categories of a SAN move under the real robot's rule and the twin's."""
    move = board.parse_san(san)
    return hops.classify(board, move, "spec"), hops.classify(board, move, "twin")


def test_a_knight_from_the_start_position_hops_under_both_rules() -> None:
    assert both(chess.Board(), "Nf3") == ("hop", "hop")


def test_a_knight_with_an_empty_l_path_slides_and_one_occupied_square_makes_it_hop() -> None:
    assert both(chess.Board(LONE_KNIGHT), "Nf3") == ("slide", "slide")
    board = chess.Board(LONE_KNIGHT)
    board.set_piece_at(chess.G3, chess.Piece(chess.PAWN, chess.BLACK))
    assert both(board, "Nf3") == ("hop", "hop")


def test_a_bishop_leaving_the_first_rank_hops_only_under_the_twins_rule() -> None:
    board = chess.Board()
    for san in ("e4", "e5"):
        board.push_san(san)
    # f1-e2 passes 35.4 mm from the king on e1 and the pawn on f2: inside the 31.9 mm sweep
    # plus their base radii, so the twin hops it; the real robot's rule slides every bishop.
    assert both(board, "Be2") == ("slide", "hop")
    assert hops.distance_mm(chess.F1, chess.E2, chess.E1) == pytest.approx(25 * 2 ** 0.5)
    assert both(chess.Board("4k3/8/8/8/8/8/8/4K1B1 w - - 0 1"), "Bd4") == ("slide", "slide")


def test_castling_and_captures_are_their_own_categories_under_both_rules() -> None:
    castle = chess.Board("4k3/8/8/8/8/8/8/4K2R w K - 0 1")
    assert both(castle, "O-O") == ("castling", "castling")
    knight_takes = chess.Board("4k3/8/8/8/8/5p2/6P1/4K1N1 w - - 0 1")
    move = knight_takes.parse_san("Nxf3")
    assert hops.spec_hops(knight_takes, move)  # g2 is occupied: it hops, but counts as a capture
    assert both(knight_takes, "Nxf3") == ("capture", "capture")


def test_an_unknown_rule_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown rule"):
        hops.classify(chess.Board(), chess.Move.from_uci("e2e4"), "paper")


def test_a_run_counts_a_short_game_and_writes_its_json(tmp_path: Path) -> None:
    pgn = tmp_path / "short.pgn"
    pgn.write_text('[Event "t"]\n\n1. e4 e5 2. Nf3 Nc6 3. Bb5 a6 *\n')
    out = tmp_path / "hops.json"
    assert hops.main(["--pgn", str(pgn), "--games", "5", "--out", str(out)]) == 0
    results = json.loads(out.read_text())
    game = results["counts"]["all"]["game"]
    assert sum(game["spec"].values()) == 6
    assert (game["spec"]["hop"], game["twin"]["hop"]) == (2, 3)  # Nf3, Nc6; and Bb5
    assert results["twin_only_hops"]["san"] == {"Bb5": 1}
    assert results["pgn"][0]["sha256"] and results["machine"]["cpu_count"]


@pytest.mark.parametrize("argv", [["--games", "0"], ["--pgn", "/no/such/file.pgn"]])
def test_bad_options_exit_2_with_one_line(argv: list[str], capsys) -> None:
    assert hops.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err
