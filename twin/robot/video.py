"""Record a clip of the simulation from the overview camera (optional: needs imageio-ffmpeg).

:class:`VideoRecorder` renders the scene's ``overview`` camera off-screen at a small size and
appends the frames to an MP4 through imageio's ffmpeg writer. imageio and imageio-ffmpeg are the
``video`` extra of the package; without them :func:`open_recorder` raises
:class:`VideoUnavailableError` with the install hint before any simulation runs.
"""

from __future__ import annotations

import os
from pathlib import Path

from twin.errors import OutputError, TwinError

#: Default clip size and rate: small, so rendering stays cheap.
VIDEO_SIZE = (640, 360)
VIDEO_FPS = 25


class VideoUnavailableError(TwinError, RuntimeError):
    """Video output was asked for but imageio / imageio-ffmpeg are not installed."""


class VideoRecorder:
    """Renders the overview camera into an MP4 (use as a context manager).

    Args:
        scene: The scene whose data is rendered.
        path: The MP4 to write.
        size: (width, height) in pixels.
        fps: Frames per second of the clip (and of the simulated time between frames).
    """

    def __init__(self, scene, path: str | os.PathLike, size: tuple[int, int] = VIDEO_SIZE,
                 fps: int = VIDEO_FPS) -> None:
        import mujoco

        imageio = _imageio()
        self.scene = scene
        self.path = Path(path)
        self.fps = fps
        width, height = size
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._writer = imageio.get_writer(str(self.path), fps=fps, codec="libx264",
                                              macro_block_size=8, quality=6)
        except OSError as exc:
            raise OutputError(f"cannot write {self.path}: {exc}") from None
        self._renderer = mujoco.Renderer(scene.model, height, width)
        self.frames = 0

    def capture(self, *_: object) -> None:
        """Render the current state and append it as a frame."""
        self._renderer.update_scene(self.scene.data, camera="overview")
        self._writer.append_data(self._renderer.render())
        self.frames += 1

    def close(self) -> None:
        """Finish the file and free the renderer."""
        self._writer.close()
        self._renderer.close()

    def __enter__(self) -> "VideoRecorder":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _imageio():
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401 - the writer's back end
    except ImportError as exc:
        raise VideoUnavailableError(
            f"video output needs imageio and imageio-ffmpeg ({exc.name} is missing): "
            "pip install 'chess-twin[video]'") from None
    return imageio


def check_video_support() -> None:
    """Raise :class:`VideoUnavailableError` now if a video could not be written."""
    _imageio()
