"""PhotoSet: a folder of board photos as classifier crops (rendered real sets, or real photos).
(The crop-window shift its subset S needs is tested in test_crops.py.)

The piece-square photos are rendered once per module at 960 x 540 (where three or four board
markers are found in the recognition view), the game photos at 320 x 180.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import chess
import cv2
import numpy as np
import pytest

from twin.core import piece_square_protocol as protocol
from twin.core.piece_square_protocol import SubImage
from twin.datagen.real_set import render_game_set, render_piece_square
from twin.perception.photo_set import PhotoSet, PhotoSetError
from twin.errors import MarkersNotFoundError, TwinError
from twin.perception import crops
from twin.perception.markers import detect_markers
from twin.perception.projection import project_board

PHOTOS = ["img_C0_R0_r0.png", "img_C0_R0_r1.png", "img_C2_R1_r0.png", "img_C5_R3_r4.png"]
PGN = """[Event "g"]
[Result "*"]

1. e4 d5 2. exd5 Qxd5 3. Nc3 *
"""


@pytest.fixture(scope="module")
def ps_folder(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("photos") / "ps"
    render_piece_square(folder, width=960, height=540, images=PHOTOS, progress=False)
    return folder


@pytest.fixture(scope="module")
def game_folder(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("game")
    (root / "g.pgn").write_text(PGN)
    folder = root / "g"
    # All but the last position: a partial set.
    render_game_set(folder, root / "g.pgn", [1], width=320, height=180,
                    images="g1_p00[0-4].png", progress=False)
    return folder


def _copy_photos(src: Path, dst: Path, names) -> Path:
    dst.mkdir()
    for name in names:
        shutil.copy(src / name, dst / name)
    return dst


# ------------------------------------------------------------------------------------------
# A rendered piece-square folder
# ------------------------------------------------------------------------------------------
def test_piece_square_folder_names_and_labels(ps_folder):
    ps = PhotoSet(ps_folder)
    assert ps.kind == "piece-square"
    assert ps.image_names() == sorted(PHOTOS)
    d = ps.available(protocol.subset_d())
    assert len(d) == 2 * 64 and {s.image_name for s in d} == {n for n in PHOTOS if "_r0" in n}
    occupancy = ps.labels(d, "occupancy")
    assert sum(occupancy) == 2 * 63
    for sub, label in zip(d, occupancy):
        assert label == int(sub.piece is not None)
    pieces = [s for s in d if s.piece is not None]
    symbols = ps.labels(pieces, "piece")
    board = protocol.layout(5, 3)
    assert symbols[:3] == [p.piece.symbol() for p in pieces[:3]]
    r_subset = ps.available(protocol.subset_r())
    assert {s.image_name for s in r_subset} == {"img_C0_R0_r1.png", "img_C5_R3_r4.png"}
    knights = [s for s in r_subset if s.image_name == "img_C5_R3_r4.png"]
    assert ps.labels(knights, "piece") == [board.piece_at(s.square).symbol() for s in knights]
    assert {s.symbol().lower() for s in map(lambda s: s.piece, knights)} == {"n"}


def test_labels_come_from_the_folder_not_the_caller(ps_folder):
    ps = PhotoSet(ps_folder)
    lying = SubImage("img_C0_R0_r0.png", chess.A1, chess.Piece.from_symbol("q"))
    with pytest.raises(PhotoSetError, match="the photo's label says R"):
        ps.labels([lying], "occupancy")
    with pytest.raises(PhotoSetError, match="a7 is empty"):
        ps.labels([SubImage("img_C0_R0_r0.png", chess.A7, None)], "piece")
    with pytest.raises(PhotoSetError, match="task"):
        ps.labels([], "colour")
    with pytest.raises(PhotoSetError, match="game set"):
        ps.game_subimages()


def test_crops_shapes_order_and_shift(ps_folder):
    ps = PhotoSet(ps_folder)
    subs = [SubImage("img_C2_R1_r0.png", chess.E4, protocol.layout(2, 1).piece_at(chess.E4)),
            SubImage("img_C0_R0_r0.png", chess.B1, chess.Piece.from_symbol("N")),
            SubImage("img_C0_R0_r0.png", chess.B1, chess.Piece.from_symbol("N"), (0.0, 0.25))]
    occ = ps.crops(subs, "occupancy")
    assert occ.shape == (3, 100, 100, 3) and occ.dtype == np.uint8
    pieces = ps.crops(subs, "piece")
    assert pieces.shape == (3, 200, 100, 3) and pieces.dtype == np.uint8
    assert ps.crops([], "piece").shape == (0, 200, 100, 3)
    # The crops are twin.perception.crops' of the photo (RGB) and its cameras.json geometry.
    image = cv2.cvtColor(cv2.imread(str(ps_folder / "img_C0_R0_r0.png")), cv2.COLOR_BGR2RGB)
    geometry = ps.geometry("img_C0_R0_r0.png")
    top = crops.occupancy_top_view(image, geometry)
    assert np.array_equal(occ[1], crops.occupancy_crop(top, chess.B1))
    assert np.array_equal(occ[2], crops.occupancy_crop(top, chess.B1, (0.0, 0.25)))
    assert not np.array_equal(occ[1], occ[2])
    assert np.array_equal(pieces[1], crops.piece_crops(image, geometry, [chess.B1])[0])
    # Order follows the sub-images, whatever the photo order.
    assert np.array_equal(ps.crops(subs[::-1], "occupancy"), occ[::-1])
    # A square's crop shows that square: occupied squares differ from the empty a7.
    empty = ps.crops([SubImage("img_C0_R0_r0.png", chess.A7, None)], "occupancy")[0]
    assert not np.array_equal(empty, occ[1])


def test_geometry_from_cameras_json_is_the_recorded_projection(ps_folder):
    ps = PhotoSet(ps_folder)
    record = json.loads((ps_folder / "cameras.json").read_text())["img_C2_R1_r0.png"]
    from twin import config

    expected = project_board(config.BoardPose(**record["board_pose"]), np.array(record["K"]),
                             np.array(record["T_world_cam"]))
    assert np.allclose(ps.geometry("img_C2_R1_r0.png").grid_px, expected.grid_px)


@pytest.mark.parametrize("with_camera", [False, True])
def test_without_cameras_json_the_markers_give_the_board(ps_folder, tmp_path, with_camera):
    folder = _copy_photos(ps_folder, tmp_path / "real", PHOTOS)
    truth = PhotoSet(ps_folder)
    if with_camera:
        record = json.loads((ps_folder / "cameras.json").read_text())[PHOTOS[0]]
        (folder / "camera.json").write_text(json.dumps(
            {"K": record["K"], "T_world_cam": record["T_world_cam"], "width": 960,
             "height": 540}))
    ps = PhotoSet(folder)
    for name in PHOTOS:
        error = np.abs(ps.geometry(name).grid_px - truth.geometry(name).grid_px).max()
        assert error < 0.5, (name, error)
    # Crops cut from the fitted board are those of the true board, give or take a pixel.
    sub = [SubImage(PHOTOS[0], chess.E2, chess.Piece.from_symbol("p"))]
    a, b = ps.crops(sub, "occupancy")[0], truth.crops(sub, "occupancy")[0]
    assert np.abs(a.astype(int) - b.astype(int)).mean() < 3
    # Each photo on its own: the ones showing three or four markers fit as well.
    single = PhotoSet(folder, markers="image")
    for name in PHOTOS:
        if len(detect_markers(single.image(name))) >= 3:
            assert np.abs(single.geometry(name).grid_px - truth.geometry(name).grid_px).max() < 3.0


def test_photos_without_markers_or_off_the_set_are_clear_errors(ps_folder, tmp_path):
    truth = PhotoSet(ps_folder)
    folder = _copy_photos(ps_folder, tmp_path / "hidden", PHOTOS[:2])
    for name in PHOTOS[:2]:  # black out every marker
        image = cv2.imread(str(folder / name))
        for corners in truth.geometry(name).markers_px.values():
            centre = corners.mean(axis=0)
            cv2.circle(image, tuple(int(v) for v in centre), 40, (0, 0, 0), -1)
        cv2.imwrite(str(folder / name), image)
    with pytest.raises(MarkersNotFoundError, match="hidden.*board markers not found"):
        PhotoSet(folder, markers="image").geometry(PHOTOS[0])
    with pytest.raises(MarkersNotFoundError, match="fitting the board to the markers of 2 photos"):
        PhotoSet(folder).crops([SubImage(PHOTOS[0], chess.A1, chess.Piece.from_symbol("R"))],
                               "occupancy")
    # A photo taken from elsewhere does not pass as one of the set.
    moved = _copy_photos(ps_folder, tmp_path / "moved", PHOTOS)
    image = cv2.imread(str(moved / PHOTOS[2]))
    cv2.imwrite(str(moved / PHOTOS[2]), np.roll(image, 12, axis=1))
    ps = PhotoSet(moved)
    assert np.abs(ps.geometry(PHOTOS[0]).grid_px - truth.geometry(PHOTOS[0]).grid_px).max() < 1.0
    with pytest.raises(PhotoSetError, match="the camera or the board moved"):
        ps.geometry(PHOTOS[2])
    # Fitted on its own markers, a moved photo is found where it is: here one of the start
    # layout, for in the ready view the pieces of a shifted layout's rank 8 hide the far markers.
    alone = _copy_photos(ps_folder, tmp_path / "alone", PHOTOS)
    image = cv2.imread(str(alone / PHOTOS[1]))
    cv2.imwrite(str(alone / PHOTOS[1]), np.roll(image, 12, axis=1))
    own_markers = PhotoSet(alone, markers="image")
    assert np.abs(own_markers.geometry(PHOTOS[1]).grid_px
                  - truth.geometry(PHOTOS[1]).grid_px - [12, 0]).max() < 2.0
    with pytest.raises(MarkersNotFoundError, match=r"id 3 \(h8\), 4 \(a8\)"):
        own_markers.geometry(PHOTOS[2])
    with_cam = PhotoSet(moved, camera={"K": np.eye(3).tolist(), "width": 64, "height": 64})
    with pytest.raises(PhotoSetError, match="960x540 px but its camera is for 64x64"):
        with_cam.geometry(PHOTOS[0])


def test_bad_folders_are_named(tmp_path):
    with pytest.raises(PhotoSetError, match="not found"):
        PhotoSet(tmp_path / "nowhere")
    with pytest.raises(PhotoSetError, match="neither piece-square photos"):
        PhotoSet(tmp_path)
    (tmp_path / "img_C0_R0_r0.png").write_bytes(b"junk")
    ps = PhotoSet(tmp_path)
    assert ps.kind == "piece-square" and ps.image_names() == ["img_C0_R0_r0.png"]
    with pytest.raises(PhotoSetError, match="cannot read the photo"):
        ps.crops([SubImage("img_C0_R0_r0.png", chess.A1, chess.Piece.from_symbol("R"))], "piece")
    with pytest.raises(PhotoSetError, match="missing"):
        ps.crops([SubImage("img_C0_R0_r1.png", chess.A1, chess.Piece.from_symbol("R"))], "piece")
    (tmp_path / "positions.json").write_text(json.dumps({"x.png": "not a fen"}))
    with pytest.raises(PhotoSetError, match="invalid FEN"):
        PhotoSet(tmp_path)
    assert issubclass(PhotoSetError, TwinError)


# ------------------------------------------------------------------------------------------
# A rendered game folder
# ------------------------------------------------------------------------------------------
def test_game_folder_labels_and_unique_pairs(game_folder):
    ps = PhotoSet(game_folder)
    assert ps.kind == "game"
    assert ps.image_names() == [f"g1_p{p:03d}.png" for p in range(5)]
    subs = ps.game_subimages()
    positions = json.loads((game_folder / "positions.json").read_text())
    assert len(positions) == 6
    pairs = {(b.piece_at(sq).symbol() if b.piece_at(sq) else None, sq)
             for b in (chess.Board(f) for f in positions.values()) for sq in chess.SQUARES}
    assert len(subs) == len(pairs)
    assert len({(s.piece.symbol() if s.piece else None, s.square) for s in subs}) == len(subs)
    first = {(s.piece.symbol() if s.piece else None, s.square): s.image_name for s in subs}
    assert first[("P", chess.E2)] == "g1_p000.png"
    assert first[("P", chess.E4)] == "g1_p001.png"
    assert first[("P", chess.D5)] == "g1_p003.png" and first[("q", chess.D5)] == "g1_p004.png"
    assert first[(None, chess.E2)] == "g1_p001.png"
    assert first[("N", chess.C3)] == "g1_p005.png"  # only in the last, missing photo
    present = ps.available(subs)
    assert all(s.image_name != "g1_p005.png" for s in present)
    assert len(present) == len(subs) - sum(s.image_name == "g1_p005.png" for s in subs)
    occupancy = ps.labels(present, "occupancy")
    assert occupancy == [int(s.piece is not None) for s in present]
    pieces = [s for s in present if s.piece is not None]
    assert ps.labels(pieces, "piece") == [s.piece.symbol() for s in pieces]
    assert ps.crops(pieces[:4], "piece").shape == (4, 200, 100, 3)
    with pytest.raises(PhotoSetError, match="missing"):
        ps.crops([s for s in subs if s.image_name == "g1_p005.png"][:1], "occupancy")
