"""Record a clip of the simulation from the overview camera (optional: needs imageio-ffmpeg).

:class:`VideoRecorder` renders the scene's ``overview`` camera off-screen at a small size and
appends the frames to an MP4 through imageio's ffmpeg writer. imageio and imageio-ffmpeg are the
``video`` extra of the package. Everything a clip needs is checked before any simulation runs
(:func:`check_video_output`): the writer and an ffmpeg binary (:class:`VideoUnavailableError`
with the install hint), the file's suffix and size (:class:`VideoOptionError`), and that the file
can be created, by creating it (and any missing folders) and removing them again
(:class:`~twin.errors.OutputError`). ffmpeg opens its output only when the first frame arrives,
so without that probe a path it cannot write (``/sys/clip.mp4``, a name too long; every folder
passes ``os.access`` for root) failed only once the simulation had started, with a traceback.

Rendering the frames is the expensive part: see :data:`twin.robot.commands.VIDEO_COST`.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

from twin.errors import OutputError
from twin.robot.errors import VideoOptionError, VideoUnavailableError

#: Default clip size and rate: small, so rendering stays cheap.
VIDEO_SIZE = (640, 360)
VIDEO_FPS = 25
#: Smallest side of a clip (px); sides must be even (H.264's 4:2:0 colour needs it).
MIN_VIDEO_SIDE = 16
#: File suffixes the ffmpeg writer takes for an H.264 clip.
VIDEO_SUFFIXES = (".mp4", ".m4v", ".mkv", ".mov", ".avi")

__all__ = ["VIDEO_FPS", "VIDEO_SIZE", "VideoOptionError", "VideoRecorder",
           "VideoUnavailableError", "check_video_output", "check_video_path",
           "check_video_support", "parse_video_size"]


def parse_video_size(text: str) -> tuple[int, int]:
    """Parse ``--video-size WxH`` (e.g. ``640x360``) into (width, height).

    Raises:
        VideoOptionError: If the text is not two whole numbers joined by ``x``, or a side is
            odd or below :data:`MIN_VIDEO_SIDE`. (The renderer's upper limit is checked by
            :func:`twin.scenes.render.check_image_size`.)
    """
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if match is None:
        raise VideoOptionError(f"--video-size must be WIDTHxHEIGHT in pixels (e.g. 640x360), "
                               f"got {text!r}")
    width, height = int(match[1]), int(match[2])
    if min(width, height) < MIN_VIDEO_SIDE or width % 2 or height % 2:
        raise VideoOptionError(f"--video-size sides must be even and at least {MIN_VIDEO_SIDE} px "
                               f"(the H.264 encoder needs even sides), got {width}x{height}")
    return width, height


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
            # Sides are even (parse_video_size): ffmpeg takes them as they are, unresized.
            self._writer = imageio.get_writer(str(self.path), fps=fps, codec="libx264",
                                              macro_block_size=2, quality=6)
        except (OSError, ValueError) as exc:
            raise OutputError(f"cannot write {self.path}: {exc}") from None
        self._renderer = mujoco.Renderer(scene.model, height, width)
        self.frames = 0

    def capture(self, *_: object) -> None:
        """Render the current state and append it as a frame.

        Raises:
            twin.errors.OutputError: If ffmpeg cannot write the file (it stopped).
        """
        self._renderer.update_scene(self.scene.data, camera="overview")
        try:
            self._writer.append_data(self._renderer.render())
        except OSError as exc:
            message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise OutputError(f"cannot write {self.path}: ffmpeg stopped ({message})") from None
        self.frames += 1

    def close(self) -> None:
        """Finish the file and free the renderer.

        Raises:
            twin.errors.OutputError: If ffmpeg cannot finish the file.
        """
        try:
            self._writer.close()
        except OSError as exc:
            message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise OutputError(f"cannot write {self.path}: ffmpeg stopped ({message})") from None
        finally:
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
    """Raise :class:`VideoUnavailableError` now if a video could not be written.

    The writer needs imageio, imageio-ffmpeg and an ffmpeg binary: the one imageio-ffmpeg ships,
    a system ffmpeg, or the one ``IMAGEIO_FFMPEG_EXE`` names (which must exist).
    """
    _imageio()
    import imageio_ffmpeg

    try:
        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        raise VideoUnavailableError(
            "video output needs an ffmpeg binary and none was found: pip install "
            "'chess-twin[video]' (imageio-ffmpeg ships one) or set IMAGEIO_FFMPEG_EXE") from None
    if shutil.which(exe) is None:
        raise VideoUnavailableError(f"video output needs ffmpeg, and {exe!r} (IMAGEIO_FFMPEG_EXE "
                                    "or imageio-ffmpeg's binary) is not an executable program")


def check_video_path(path: str | os.PathLike) -> Path:
    """Check that a clip can be written at ``path``, leaving nothing behind; return the path.

    The file is opened for appending (an existing file keeps its bytes) and removed again if
    it did not exist; missing parent folders are created for the probe and removed after it
    (the recorder creates them again).

    Raises:
        OutputError: If the path is a folder, or the file or its folders cannot be created.
        VideoOptionError: If the suffix is not one of :data:`VIDEO_SUFFIXES`.
    """
    out = Path(path)
    created: list[Path] = []
    try:
        if out.is_dir():
            raise OutputError(f"cannot write {out}: it is a directory")
        if out.suffix.lower() not in VIDEO_SUFFIXES:
            raise VideoOptionError(f"--video must name a {', '.join(VIDEO_SUFFIXES)} file, got "
                                   f"{str(out)!r}")
        folder = out.parent
        missing = []
        while not folder.exists():
            missing.append(folder)
            folder = folder.parent
        if not folder.is_dir():
            raise OutputError(f"cannot write {out}: {folder} is not a directory")
        for folder in reversed(missing):
            folder.mkdir()
            created.append(folder)
        existed = out.exists()
        with open(out, "ab"):
            pass
        if not existed:
            out.unlink()
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        for folder in reversed(created):
            try:
                folder.rmdir()
            except OSError:
                pass
    return out


def check_video_output(path: str | os.PathLike) -> Path:
    """Check everything a clip at ``path`` needs (writer, ffmpeg, suffix, the file); return it.

    Raises:
        VideoUnavailableError: See :func:`check_video_support`.
        VideoOptionError: See :func:`check_video_path`.
        twin.errors.OutputError: See :func:`check_video_path`.
    """
    check_video_support()
    return check_video_path(path)
