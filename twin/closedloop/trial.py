"""One grasp trial in physics, planned from the robot's belief and scored from the truth.

A :class:`GraspRig` holds one condition's scene (one piece on its square, prepared for motion),
its renderer and its clean hover capture. :meth:`GraspRig.run` carries out one trial:

1. the piece is put at the condition's shifted pose with a random yaw (the truth);
2. one draw of the error model (:class:`~twin.closedloop.error_model.ErrorModel`);
3. the robot localizes the board through the erroneous camera model
   (:mod:`twin.closedloop.belief`) and believes the piece at its square's centre;
4. with ``recentre``, it moves to the approach pose and looks (:mod:`twin.closedloop.recentre`),
   with ``hand_eye_check`` also at its gripper in the same image, and recalibrates its belief
   (:mod:`twin.closedloop.finger_check`);
5. a real grasp in physics, the fingers closing along the ranks as on the real robot
   (:data:`~twin.core.motion_config.REAL_HAND_YAWS`: the benchmark has no neighbouring pieces
   for the open fingers to meet): descend, close the printed fingers, lift, carry to the target
   square
   (:func:`twin.core.grasp_shifts.target_square`), lower, release, lift; every target from the
   belief plus the compensation, the arm adding its own positioning error;
6. scoring from MuJoCo's data (:func:`score`).

A trial is **correct** when the grasp held the piece, it was carried, and it ends upright
(:data:`~twin.core.motion_config.UPRIGHT_TOLERANCE_DEG`) with its axis within
:data:`~twin.core.motion_config.PLACE_TOLERANCE` of the target square's centre per axis (the
tolerance ``twin move``'s verification uses), no other piece moved by more than
:data:`~twin.core.motion_config.DISPLACEMENT_TOLERANCE`. Failures are classified: ``missed``
(the fingers closed on nothing), ``collided`` (a finger came down on the piece: blocked),
``knocked_over``, ``slipped`` (lost on the way), ``misplaced`` (set down off the target),
``displaced`` (another piece moved), ``localization`` (the board was not localized),
``unreachable`` and ``blow_up``.
"""

from __future__ import annotations

import math
import time
import zlib
from dataclasses import dataclass, field

import chess
import mujoco
import numpy as np

from twin import board_geometry
from twin.closedloop.belief import HoverCapture, localized_world
from twin.closedloop.error_model import ErrorModel
from twin.closedloop.finger_check import GripperModel, recalibrated
from twin.closedloop.recentre import recentre as recentre_piece
from twin.core import motion_config
from twin.core.grasp_shifts import Condition, target_square
from twin.core.plan import Step
from twin.core.transforms import quat_z
from twin.errors import BoardNotInViewError, InconsistentMarkersError, MarkersNotFoundError
from twin.kinematics.errors import UnreachablePoseError
from twin.perception.localization_scene import true_board_pose
from twin.robot.arm_planner import ArmPlanner
from twin.robot.errors import GraspFailedError, PhysicsBlowUpError
from twin.robot.grasp_check import GraspOutcome
from twin.robot.runner import MotionRunner
from twin.robot.sim_setup import prepare_scene
from twin.robot.verify import tilt_deg
from twin.robot.waypoints import step_chain
from twin.robot.world_model import WorldModel
from twin.scenes.builder import SceneConfig, build_scene, piece_body_name
from twin.scenes.render import SceneRenderer, extrinsics

#: s of simulated time the piece is left to settle after the fingers let go.
SETTLE_TIME = 0.3
#: Failure kinds (see the module docstring).
FAILURES = ("missed", "collided", "knocked_over", "slipped", "misplaced", "displaced",
            "localization", "unreachable", "blow_up")


@dataclass
class TrialResult:
    """One trial's outcome (lengths in mm in :meth:`to_dict`)."""

    condition: Condition
    trial: int
    correct: bool
    failure: str = ""
    detail: str = ""
    yaw_deg: float = 0.0
    grasp_offset: tuple[float, float] = (0.0, 0.0)
    belief_error: tuple[float, float] = (0.0, 0.0)
    final_error: tuple[float, float] | None = None
    look: dict | None = None
    wall_s: float = 0.0
    sim_s: float = 0.0
    look_wall_s: float = 0.0
    grasp: dict | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        mm = lambda v: None if v is None else [round(float(x) * 1e3, 3) for x in v]  # noqa: E731
        return {**self.condition.to_dict(), "trial": self.trial, "correct": self.correct,
                "failure": self.failure or None, "detail": self.detail,
                "yaw_deg": round(self.yaw_deg, 2), "grasp_offset_mm": mm(self.grasp_offset),
                "belief_error_mm": mm(self.belief_error), "final_error_mm": mm(self.final_error),
                "look": self.look, "wall_s": round(self.wall_s, 3), "sim_s": round(self.sim_s, 3),
                "look_wall_s": round(self.look_wall_s, 3), "grasp": self.grasp}


def trial_rng(seed: int, condition: Condition, trial: int) -> np.random.Generator:
    """Return a trial's own generator: the same for a seed, whatever ran before it."""
    return np.random.default_rng([seed, zlib.crc32(condition.key.encode()), trial])


def score(scene, name: str, target: chess.Square, others_before: dict[str, np.ndarray],
          outcome: GraspOutcome | None, error: str) -> tuple[bool, str, str, np.ndarray]:
    """Score a trial from the simulator's truth.

    Returns:
        (correct, failure kind, detail, board-frame (dx, dy) of the piece from the target).
    """
    pos, R = scene.piece_pose(name)
    pose = true_board_pose(scene)
    offset = board_geometry.world_to_board(pos[None], pose)[0, :2] - \
        board_geometry.square_centre_board(target)
    tilt = tilt_deg(R)
    moved = {k: float(np.linalg.norm(scene.piece_pose(k)[0] - p))
             for k, p in others_before.items()}
    if tilt > motion_config.UPRIGHT_TOLERANCE_DEG:
        return False, "knocked_over", f"the piece ends tilted by {tilt:.0f} deg", offset
    if outcome is not None and not outcome.success:
        if outcome.opening > outcome.expected_max:
            return False, "collided", outcome.reason, offset
        if "slipped" in outcome.reason:
            return False, "slipped", outcome.reason, offset
        return False, "missed", outcome.reason, offset
    if error:
        return False, "blow_up" if "blow-up" in error else "slipped", error, offset
    if np.any(np.abs(offset) > motion_config.PLACE_TOLERANCE):
        return False, "misplaced", (f"set down {np.round(offset * 1e3, 1).tolist()} mm from "
                                    f"{chess.square_name(target)}'s centre"), offset
    far = {k: v for k, v in moved.items() if v > motion_config.DISPLACEMENT_TOLERANCE}
    if far:
        moved_text = ", ".join(f"{k} moved {v * 1e3:.1f} mm" for k, v in far.items())
        return False, "displaced", moved_text, offset
    return True, "", "", offset


class GraspRig:
    """One condition's scene and its clean hover capture (see the module docstring).

    Args:
        condition: The condition.
        speed: Speed scale of the arm.
        panda_path: A Panda model directory.
        capture: Take the hover capture (False: only truth-belief trials without a look can
            run; the look turns the hand as it was at the hover pose).
    """

    def __init__(self, condition: Condition, *, speed: float = 1.0, panda_path=None,
                 capture: bool = True) -> None:
        self.condition = condition
        self.speed = speed
        square, piece_type = condition.chess_square, condition.piece_type
        board = chess.Board(None)
        board.set_piece_at(square, chess.Piece(piece_type, chess.WHITE))
        offset = condition.offset()
        scene = build_scene(SceneConfig(fen=board.fen(), offsets={square: tuple(offset)},
                                        reserve=False, panda_path=panda_path))
        self.scene = prepare_scene(scene)
        self.name = self.scene.placements[0].name
        self.piece = chess.Piece(piece_type, chess.WHITE)
        self.target = target_square(square)
        data = self.scene.data
        self._initial = (data.qpos.copy(), data.ctrl.copy())
        joint = self.scene.model.body(piece_body_name(self.name)).jntadr[0]
        self._piece_adr = int(self.scene.model.jnt_qposadr[joint])
        self._facing = self.scene.placements[0].yaw
        self.renderer = SceneRenderer(self.scene)
        self.capture = HoverCapture.take(self.scene, self.renderer) if capture else None
        self.R_hover = (self.capture.T_world_cam[:3, :3] if self.capture is not None
                        else extrinsics(self.scene, "hover")[:3, :3])
        self._gripper: GripperModel | None = None

    @property
    def gripper(self) -> GripperModel:
        """The robot's model of its gripper (built on first use: the hand-eye check)."""
        if self._gripper is None:
            self._gripper = GripperModel(self.scene)
        return self._gripper

    def close(self) -> None:
        self.renderer.close()

    def _reset(self, yaw: float, piece_offset: np.ndarray | None = None) -> None:
        model, data = self.scene.model, self.scene.data
        mujoco.mj_resetData(model, data)
        data.qpos[:], data.ctrl[:] = self._initial
        if piece_offset is not None:  # board frame -> world
            R = board_geometry.board_rotation(self.scene.config.board_pose.yaw)[:2, :2]
            data.qpos[self._piece_adr:self._piece_adr + 2] += R @ np.asarray(piece_offset)
        data.qpos[self._piece_adr + 3:self._piece_adr + 7] = quat_z(yaw)
        mujoco.mj_forward(model, data)

    def run(self, trial: int, seed: int, model: ErrorModel, *, belief: str = "localized",
            compensation: tuple[float, float] = (0.0, 0.0), recentre: bool = False,
            hand_eye_check: bool = True,
            piece_offset: np.ndarray | None = None) -> TrialResult:
        """Run one trial (see the module docstring).

        Args:
            trial: Its index in the condition.
            seed: The benchmark's seed.
            model: The error model.
            belief: ``localized`` (the robot's own localization) or ``truth`` (the oracle).
            compensation: World (dx, dy) the robot adds to its targets (m).
            recentre: Look at the piece before descending and correct the grasp point.
            hand_eye_check: With ``recentre``, also check the calibration on the gripper in the
                look's image and recalibrate the belief (it then adds no compensation).
            piece_offset: An extra board-frame (dx, dy) of the piece from the condition's pose
                (m), for mapping the grasp's capture range.
        """
        wall = time.perf_counter()
        rng = trial_rng(seed, self.condition, trial)
        extra_yaw = float(rng.uniform(-math.pi, math.pi))
        self._reset(self._facing + extra_yaw, piece_offset)
        draw = model.draw(rng, self.R_hover)
        result = TrialResult(self.condition, trial, False, yaw_deg=math.degrees(extra_yaw))
        scene, square = self.scene, self.condition.chess_square
        truth = true_board_pose(scene)
        if belief == "truth":
            world = WorldModel(truth, compensation=compensation)
        else:
            try:
                world, _ = localized_world(scene, self.capture, draw, rng, compensation)
            except (MarkersNotFoundError, InconsistentMarkersError, BoardNotInViewError) as exc:
                result.failure, result.detail = "localization", str(exc)
                result.wall_s = time.perf_counter() - wall
                return result
        true_centre = board_geometry.square_centre_world(square, truth)[:2]
        result.belief_error = tuple(world.square_xy(square) - true_centre)
        runner = MotionRunner(scene, speed=self.speed, prepared=True,
                              planner=ArmPlanner(board_yaw=world.board_pose.yaw,
                                                 hand_yaws=motion_config.REAL_HAND_YAWS))
        runner.arm_error = np.asarray(draw.arm_board, dtype=float)
        offset = world.commanded_offset() + runner.arm_error
        step = Step("hop", self.piece, square, self.target)
        outcome, error = None, ""
        try:
            if recentre:
                look_wall = time.perf_counter()
                look = recentre_piece(runner, self.renderer, draw, world, step, self.name,
                                      offset, rng, self.capture.hand_yaw,
                                      self.capture.camera_from_tcp,
                                      self.gripper if hand_eye_check else None)
                R_hover = self.capture.believed_camera(draw)[:3, :3]
                world = recalibrated(world, look.calibration_optical, R_hover).with_piece(
                    self.name, look.xy)
                offset = world.commanded_offset() + runner.arm_error
                result.look = look.to_dict()
                result.look_wall_s = time.perf_counter() - look_wall
            chain = step_chain(step, self.name, world.board_pose,
                               source_xy=world.piece_at(self.name, square), offset=offset)
            planned = runner.planner.plan(chain, runner.executor.arm_q())
            piece_now = scene.piece_pose(self.name)[0]
            grasp_point = chain.items[0].end
            result.grasp_offset = tuple(
                board_geometry.world_to_board(grasp_point[None], truth)[0, :2]
                - board_geometry.world_to_board(piece_now[None], truth)[0, :2])
            try:
                chain_result = runner.run_chain(planned)
                outcome = chain_result.grasp
            except GraspFailedError as exc:
                outcome = exc.outcome
                runner.executor.move_gripper(runner.open_gap)
            runner.executor.hold(SETTLE_TIME)
        except UnreachablePoseError as exc:
            result.failure, result.detail = "unreachable", str(exc)
        except PhysicsBlowUpError as exc:
            error = f"physics blow-up: {exc}"
        result.sim_s = runner.time
        if not result.failure:
            correct, failure, detail, final = score(scene, self.name, self.target, {}, outcome,
                                                    error)
            result.correct, result.failure, result.detail = correct, failure, detail
            result.final_error = tuple(final)
        result.grasp = outcome.to_dict() if outcome is not None else None
        result.wall_s = time.perf_counter() - wall
        return result
