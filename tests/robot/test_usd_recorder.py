"""Tests of twin.robot.usd_recorder: a move as USD time samples (``twin move --usd``).

The hook is tested on a falling box (no robot: fast); the command on one short move, e2e4 with
the truth belief at full speed, whose pawn must travel two squares in the samples.
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path
from types import SimpleNamespace

import chess
import mujoco
import numpy as np
import pytest
from pxr import Usd

from twin import board_geometry, config
from twin.cli import EXIT_ERROR, main
from twin.robot.usd_recorder import UsdRecorder
from twin.robot.video import VIDEO_FPS

BOX = """<mujoco><option timestep="0.002"/><worldbody>
  <geom name="ground" type="plane" size="1 1 0.1"/>
  <body name="box" pos="0 0 2"><freejoint/><geom type="box" size="0.05 0.05 0.05"/></body>
  <body name="post" pos="0.5 0 0.1"><geom type="cylinder" size="0.02 0.1"/></body>
</worldbody></mujoco>"""


class Stepper:
    """The executor's frame hook (``on_frame`` every ``frame_period`` s), over a bare model."""

    def __init__(self, data: mujoco.MjData, model: mujoco.MjModel) -> None:
        self.model, self.data = model, data
        self.on_frame, self.frame_period, self._next = None, 1.0, 0.0

    def set_frame_callback(self, on_frame, fps: float) -> None:
        self.on_frame, self.frame_period, self._next = on_frame, 1.0 / fps, self.data.time

    def step(self) -> None:
        mujoco.mj_step(self.model, self.data)
        if self.on_frame is not None and self.data.time >= self._next - 1e-9:
            self._next += self.frame_period
            self.on_frame(self)


def _falling_box():
    model = mujoco.MjModel.from_xml_string(BOX)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return SimpleNamespace(model=model, data=data, spec=None, board=chess.Board())


def test_a_falling_box_is_sampled_at_the_frame_rate(tmp_path: Path) -> None:
    scene = _falling_box()
    stepper = Stepper(scene.data, scene.model)
    recorder = UsdRecorder(scene, tmp_path / "fall.usda", fps=20)
    recorder.attach(stepper)
    for _ in range(250):  # 0.5 s: free fall from 2 m, far from the ground
        stepper.step()
    recorder.detach(stepper)
    assert stepper.on_frame is None
    stage = Usd.Stage.Open(str(recorder.close()))
    assert stage.GetTimeCodesPerSecond() == 20 and stage.GetEndTimeCode() == pytest.approx(10)
    translate = stage.GetPrimAtPath("/World/box").GetAttribute("xformOp:translate")
    codes = translate.GetTimeSamples()
    assert codes == pytest.approx([0.002 * 20, *range(1, 11)])  # the first step, then 1/20 s
    again = _falling_box()  # the same fall, step by step: the samples are its states
    heights = [2.0]
    for _ in range(250):
        mujoco.mj_step(again.model, again.data)
        heights.append(again.data.body("box").xpos[2])
    for code in codes:
        assert translate.Get(code)[2] == pytest.approx(heights[round(code / 20 / 0.002)], abs=1e-9)
    assert translate.Get(codes[-1])[2] < 2 - 1.2  # half a second of free fall: 1.23 m
    post = stage.GetPrimAtPath("/World/post").GetAttribute("xformOp:translate")
    assert post.GetTimeSamples() == [] and tuple(post.Get()) == pytest.approx((0.5, 0, 0.1))


def test_beside_a_video_the_recorder_takes_its_frames(tmp_path: Path) -> None:
    scene = _falling_box()
    stepper = Stepper(scene.data, scene.model)
    video_frames = []
    stepper.set_frame_callback(lambda ex: video_frames.append(ex.data.time), 25)
    recorder = UsdRecorder(scene, tmp_path / "fall.usd", fps=10)
    recorder.attach(stepper)
    for _ in range(100):  # 0.2 s: frames at 0.002, 0.04, ..., 0.2
        stepper.step()
    assert recorder.fps == 25 and len(video_frames) == recorder.frames == 6
    recorder.detach(stepper)
    for _ in range(20):
        stepper.step()
    assert len(video_frames) == 7 and recorder.frames == 6  # the video's hook alone again


@pytest.fixture(scope="module")
def recorded_move(tmp_path_factory) -> SimpleNamespace:
    out = tmp_path_factory.mktemp("move") / "e2e4.usd"
    fen = "4k3/8/8/8/8/8/4P3/4K3 w - - 0 1"
    text = io.StringIO()  # a module's fixture has no capsys
    with contextlib.redirect_stdout(text):
        status = main(["move", "--fen", fen, "--move", "e2e4", "--belief", "truth", "--speed",
                       "1", "--json", "--usd", str(out)])
    assert status == 0
    return SimpleNamespace(stage=Usd.Stage.Open(str(out)), report=json.loads(text.getvalue()),
                           path=out)


@pytest.mark.slow
def test_the_pawns_samples_go_from_e2_to_e4(recorded_move) -> None:
    stage = recorded_move.stage
    translate = stage.GetPrimAtPath("/World/piece_Pe2").GetAttribute("xformOp:translate")
    codes = translate.GetTimeSamples()
    first, last = np.array(translate.Get(codes[0])), np.array(translate.Get(codes[-1]))
    pose = config.BoardPose()
    e2, e4 = (board_geometry.square_centre_world(chess.parse_square(s), pose) for s in ("e2", "e4"))
    np.testing.assert_allclose(first[:2], e2[:2], atol=1e-3)
    np.testing.assert_allclose(last[:2], e4[:2], atol=3e-3)
    assert np.linalg.norm(last - first) == pytest.approx(2 * config.SQUARE_SIZE, abs=3e-3)
    # Time codes are frames at the video's rate, from the move's start to its end.
    assert stage.GetTimeCodesPerSecond() == VIDEO_FPS
    assert codes[-1] / VIDEO_FPS == pytest.approx(recorded_move.report["duration_s"], abs=0.05)
    assert recorded_move.report["usd"] == str(recorded_move.path)  # the JSON names the file
    dt = 0.002  # twin.scenes.builder.TIMESTEP: the first frame comes with the first step
    assert codes[0] == pytest.approx(dt * VIDEO_FPS) and np.diff(codes[1:-1]) == pytest.approx(1)


@pytest.mark.slow
def test_the_arm_is_animated_and_the_board_is_not(recorded_move) -> None:
    stage = recorded_move.stage
    for link in ("link1", "link4", "hand", "left_finger"):
        orient = stage.GetPrimAtPath(f"/World/panda/{link}").GetAttribute("xformOp:orient")
        samples = orient.GetTimeSamples()
        assert len(samples) > 10, link
        assert orient.Get(samples[0]) != orient.Get(samples[len(samples) // 2]), link
    board = stage.GetPrimAtPath("/World/board").GetAttribute("xformOp:translate")
    assert board.GetTimeSamples() == []
    king = stage.GetPrimAtPath("/World/piece_Ke1").GetAttribute("xformOp:translate")
    path = np.array([king.Get(c) for c in king.GetTimeSamples()] or [king.Get()])
    assert np.abs(path - path[0]).max() < 2e-3  # the other pieces stay put
    assert (recorded_move.path.parent / "e2e4_textures" / "board.png").is_file()


@pytest.mark.slow
def test_the_recording_passes_openusds_validators(recorded_move) -> None:
    from pxr import UsdValidation

    registry = UsdValidation.ValidationRegistry()
    context = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators())
    assert [e.GetMessage() for e in context.Validate(recorded_move.stage)] == []


@pytest.fixture
def no_scene(monkeypatch):
    import twin.scenes.builder

    def refuse(*args, **kwargs):
        raise AssertionError("a scene was built: the error came after the work started")

    monkeypatch.setattr(twin.scenes.builder, "build_scene", refuse)


@pytest.mark.parametrize("argv, words", [
    (["move", "--move", "e2e4", "--usd", "{d}/m.mp4"], ".usd, .usda, .usdc"),
    (["move", "--move", "e2e4", "--usd", "{d}/kept.txt/m.usd"], "not a writable directory"),
    (["move", "--move", "e2e4", "--usd", "{d}/kept.txt/m.usdz"], "not a writable directory"),
    (["move", "--move", "e2e4", "--usd", "/proc/twin_test/m.usd"], "cannot write"),
])
def test_bad_usd_paths_are_one_line_before_the_move(argv, words, tmp_path, no_scene,
                                                    capsys) -> None:
    (tmp_path / "kept.txt").write_text("kept\n")
    status = main([a.format(d=tmp_path) for a in argv])
    err = capsys.readouterr().err
    assert status == EXIT_ERROR, err
    assert err.startswith("twin: error: ") and err.count("\n") == 1 and words in err, err
    assert [p.name for p in tmp_path.iterdir()] == ["kept.txt"]
