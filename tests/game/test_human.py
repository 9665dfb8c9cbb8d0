"""Tests of twin.game.human: the human's hand on the physics state, its imprecision, replays."""

import io

import chess
import chess.pgn
import numpy as np
import pytest

from twin import config
from twin.board_geometry import square_centre_board, world_to_board
from twin.game.errors import GameError
from twin.game.human import Imprecision, ReplayMoves, SimulatedHuman, apply_move
from twin.game.perceive import read_placement
from twin.robot.executor import Executor
from twin.robot.registry import PieceRegistry
from twin.robot.sim_setup import prepare_scene
from twin.robot.verify import in_capture_box
from twin.scenes.builder import build_scene

#: Black to move with every special move at hand: O-O, O-O-O, dxe3 en passant (White's pawn
#: just came to e4), Qxg1 and a promotion on b1.
SPECIAL = "r3k2r/8/8/8/3pP3/8/1p4q1/4K1R1 b kq e3 0 1"


def _table(fen: str):
    scene = prepare_scene(build_scene(fen=fen))
    return scene, Executor(scene), PieceRegistry.from_scene(scene)


@pytest.fixture(scope="module")
def special():
    return _table(SPECIAL)


@pytest.mark.parametrize("uci, kind", [("e8g8", "castling"), ("e8c8", "castling"),
                                       ("d4e3", "en passant"), ("g2g1", "capture"),
                                       ("b2b1q", "promotion"), ("b2b1n", "under-promotion")])
def test_a_move_by_hand_leaves_the_position_after_it_in_physics(uci, kind):
    scene, executor, registry = _table(SPECIAL)
    board = chess.Board(SPECIAL)
    move = chess.Move.from_uci(uci)
    done = apply_move(scene, executor, registry, board, move, np.random.default_rng(3))
    after = board.copy()
    after.push(move)
    assert read_placement(scene).board_fen() == after.board_fen(), kind
    assert registry.piece_map() == after.piece_map()
    for name in done.set_aside:  # captured pieces and a promoted pawn lie in the capture box
        assert in_capture_box(scene.piece_pose(name)[0])
    assert len(done.set_aside) == (board.is_capture(move)) + (move.promotion is not None)
    assert board.fen() == SPECIAL  # the board itself is the caller's to push


def test_pieces_land_off_centre_within_the_imprecision(special):
    scene, executor, registry = _table(SPECIAL)
    board = chess.Board(SPECIAL)
    done = apply_move(scene, executor, registry, board, chess.Move.from_uci("e8g8"),
                      np.random.default_rng(0), Imprecision(nudge_probability=0.0))
    pose = scene.config.board_pose
    for name, (dx, dy) in done.placed_mm.items():
        square = next(sq for sq, n in registry.on_board.items() if n == name)
        actual = (world_to_board(scene.piece_pose(name)[0], pose)[:2]
                  - square_centre_board(square)) * 1e3
        assert max(abs(dx), abs(dy)) <= config.HUMAN_OFFSET_MAX * 1e3 + 1e-9
        assert np.allclose(actual, (dx, dy), atol=0.5)  # settled where it was set down
    assert any(max(abs(v) for v in xy) > 0.1 for xy in done.placed_mm.values())


def test_the_imprecision_follows_its_distribution():
    rng = np.random.default_rng(1)
    hand = Imprecision()
    offsets = np.array([hand.offset(rng) for _ in range(4000)])
    assert np.abs(offsets).max() <= config.HUMAN_OFFSET_MAX
    assert 0.8 * config.HUMAN_OFFSET_SIGMA < offsets.std() < 1.05 * config.HUMAN_OFFSET_SIGMA
    assert not Imprecision.exact().offset(rng).any() and Imprecision.exact().yaw(rng) == 0.0


def test_a_nudged_neighbour_moves_but_stays_on_its_square():
    scene, executor, registry = _table(chess.STARTING_FEN)
    board = chess.Board()
    done = apply_move(scene, executor, registry, board, chess.Move.from_uci("g1f3"),
                      np.random.default_rng(5), Imprecision(nudge_probability=1.0))
    assert len(done.nudged) == 1
    (name, push), = done.nudged.items()
    assert 0 < np.hypot(*push) <= config.HUMAN_NUDGE_MAX * 1e3 + 1e-6
    after = board.copy()
    after.push_uci("g1f3")
    assert read_placement(scene).board_fen() == after.board_fen()


def _game(moves: str) -> chess.pgn.Game:
    return chess.pgn.read_game(io.StringIO(f"1. {moves} *"))


class _Fixed:
    def next_move(self, board):
        return next(iter(board.legal_moves))


def test_a_replay_plays_its_game_and_hands_over_when_it_cannot_follow():
    replay = ReplayMoves(_game("e4 e5 2. Nf3 Nc6"), fallback=_Fixed())
    board = chess.Board()
    board.push_uci("e2e4")
    assert replay.next_move(board) == chess.Move.from_uci("e7e5")
    board.push_uci("e7e5")
    board.push_uci("d2d4")  # the robot leaves the game: Nc6 is still legal, and played
    assert replay.next_move(board) == chess.Move.from_uci("b8c6")
    board = chess.Board("4k3/8/8/8/8/8/8/4K2R b K - 0 1")  # where the game's e4 is illegal
    replay = ReplayMoves(_game("e4 e5"), fallback=_Fixed())
    assert replay.next_move(board) in board.legal_moves and replay.left_at == 0
    with pytest.raises(GameError, match="replay"):
        ReplayMoves(_game("e4 e5")).next_move(board)


def test_the_human_refuses_an_illegal_move_from_its_source(special):
    class Bad:
        def next_move(self, board):
            return chess.Move.from_uci("a1a2")

    scene, executor, registry = special
    with pytest.raises(GameError, match="illegal"):
        SimulatedHuman(Bad()).play(scene, executor, registry, chess.Board(SPECIAL),
                                   np.random.default_rng(0))
