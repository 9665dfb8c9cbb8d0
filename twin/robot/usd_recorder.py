"""Record a move as USD time samples: every moving body's pose at a frame rate (``--usd``).

:class:`UsdRecorder` hooks into the executor as :class:`twin.robot.video.VideoRecorder` does
(``on_frame``, every ``1 / fps`` s of simulated time), but instead of rendering a frame it copies
the world poses (``xpos``, ``xquat``) of the bodies that can move: those not welded to the world
(the arm's links, the fingers, every piece). That costs next to nothing beside the physics. When
the move is over, the scene's stage (:class:`twin.scenes.usd.SceneStage`) is built once and each
body that moved gets its poses as time samples (time code = frame, ``timeCodesPerSecond`` = the
frame rate, so a player shows the move in simulated time); a body that stayed put keeps one
value. With ``--video`` too, both recorders share the executor's frames.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import numpy as np

from twin.robot.video import VIDEO_FPS

#: A body whose position (m) and quaternion change less than this over the recording keeps a
#: single value instead of time samples.
STILL = 1e-7

T = TypeVar("T")


class UsdRecorder:
    """Collects the moving bodies' poses of a scene and writes them as an animated USD.

    Args:
        scene: The scene the executor steps (``runner.scene``).
        path: The USD layer or package to write.
        fps: Samples per second of simulated time (the executor's rate when chained to a video).
    """

    def __init__(self, scene, path: str | os.PathLike, fps: float = VIDEO_FPS) -> None:
        self.scene = scene
        self.path = Path(path)
        self.fps = float(fps)
        self.bodies = np.flatnonzero(scene.model.body_weldid != 0)
        self._pos: list[np.ndarray] = []
        self._quat: list[np.ndarray] = []
        self._times: list[float] = []
        self._previous = None
        self._start = 0.0

    @property
    def frames(self) -> int:
        """Samples taken so far."""
        return len(self._times)

    def attach(self, executor) -> None:
        """Sample from now on, with every frame of ``executor`` (beside its frame callback if it
        has one, at that callback's rate). Time code 0 is now; as a video's, the first frame
        comes with the first physics step (code ``timestep * fps``), frame k at code k."""
        previous = self._previous = executor.on_frame
        self._start = float(self.scene.data.time)
        if previous is None:
            executor.set_frame_callback(self.capture, self.fps)
        else:
            self.fps = 1.0 / executor.frame_period

            def both(ex) -> None:
                previous(ex)
                self.capture(ex)

            executor.on_frame = both

    def detach(self, executor) -> None:
        """Stop sampling: the executor's frame callback is the one it had before :meth:`attach`."""
        executor.on_frame = self._previous

    def capture(self, *_: object) -> None:
        """Copy the present poses of the moving bodies."""
        data = self.scene.data
        self._pos.append(data.xpos[self.bodies].copy())
        self._quat.append(data.xquat[self.bodies].copy())
        self._times.append(float(data.time))

    def close(self) -> Path:
        """Take the final state as the last sample and write the file; return its path.

        Raises:
            twin.errors.OutputError: If the file cannot be written.
        """
        from twin.scenes.usd import SceneStage

        if not self._times or self.scene.data.time > self._times[-1] + 1e-9:
            self.capture()
        pos, quat = np.stack(self._pos), np.stack(self._quat)
        # q and -q are one rotation: keep each body's samples on one side, so that the player's
        # interpolation between two samples takes the short way.
        for k in range(1, len(quat)):
            flip = np.einsum("ij,ij->i", quat[k], quat[k - 1]) < 0
            quat[k, flip] *= -1
        codes = (np.array(self._times) - self._start) * self.fps
        stage = SceneStage(self.scene.model, self.scene.spec, fen=self.scene.board.fen())
        stage.set_poses(self.scene.data)  # the bodies welded to the world
        moved = (np.abs(pos - pos[0]).max(axis=(0, 2)) > STILL) | \
                (np.abs(quat - quat[0]).max(axis=(0, 2)) > STILL)
        for i, body in enumerate(self.bodies):
            if not moved[i]:
                stage.set_pose(int(body), pos[0, i], quat[0, i])
                continue
            for k, code in enumerate(codes):
                stage.set_pose(int(body), pos[k, i], quat[k, i], time=float(code))
        stage.set_time_range(float(codes[-1]), self.fps)
        return stage.save(self.path)


def recorded(runner, path: str | os.PathLike | None, action: Callable[[], T]) -> Callable[[], T]:
    """Wrap an action of the runner so that it is recorded into the USD at ``path`` (None: the
    action as it is). The file is written when the action returns."""
    if path is None:
        return action

    def run() -> T:
        recorder = UsdRecorder(runner.scene, path)
        recorder.attach(runner.executor)
        try:
            result = action()
        finally:
            recorder.detach(runner.executor)
        recorder.close()
        return result

    return run
