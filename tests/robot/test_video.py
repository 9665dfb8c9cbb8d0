"""Tests of twin.robot.video: the clip's options checked before the simulation, and a tiny clip."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from twin.errors import OutputError
from twin.robot.errors import VideoOptionError, VideoUnavailableError
from twin.robot.video import (
    VIDEO_SIZE,
    check_video_output,
    check_video_path,
    check_video_support,
    parse_video_size,
)


def test_video_sizes() -> None:
    assert parse_video_size("320x180") == (320, 180)
    assert parse_video_size(" 1280X720 ") == (1280, 720)
    assert VIDEO_SIZE == (640, 360)  # the default, as before --video-size
    for bad, words in (("320", "WIDTHxHEIGHT"), ("axb", "WIDTHxHEIGHT"), ("-2x4", "WIDTHxHEIGHT"),
                       ("321x180", "even"), ("8x8", "at least 16"), ("0x0", "at least")):
        with pytest.raises(VideoOptionError, match=words):
            parse_video_size(bad)


def test_a_writable_path_is_probed_and_left_as_it_was(tmp_path: Path) -> None:
    new = tmp_path / "deeper" / "still" / "clip.mp4"
    assert check_video_path(new) == new
    assert not (tmp_path / "deeper").exists()  # the probe's folders are gone again
    old = tmp_path / "old.mp4"
    old.write_bytes(b"an earlier clip")
    stamp = os.stat(old).st_mtime_ns
    check_video_path(old)
    assert old.read_bytes() == b"an earlier clip" and os.stat(old).st_mtime_ns == stamp


def test_paths_no_clip_can_be_written_to_are_refused(tmp_path: Path) -> None:
    (tmp_path / "folder.mp4").mkdir()
    (tmp_path / "afile").write_text("x")
    cases = [
        (tmp_path / "folder.mp4", OutputError, "it is a directory"),
        (tmp_path / "afile" / "clip.mp4", OutputError, "is not a directory"),
        (tmp_path / ("x" * 300 + ".mp4"), OutputError, "cannot write"),
        (tmp_path / "clip.txt", VideoOptionError, r"\.mp4"),
        (tmp_path / "clip", VideoOptionError, r"\.mp4"),
    ]
    if Path("/proc").is_dir():
        cases.append((Path("/proc/twin_test/clip.mp4"), OutputError, "cannot write"))
    for path, error, words in cases:
        with pytest.raises(error, match=words):
            check_video_path(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "folder.mp4"]


def test_missing_ffmpeg_is_reported(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    pytest.importorskip("imageio_ffmpeg")
    import imageio_ffmpeg

    monkeypatch.setenv("IMAGEIO_FFMPEG_EXE", str(tmp_path / "no-ffmpeg"))
    with pytest.raises(VideoUnavailableError, match="no-ffmpeg"):
        check_video_support()
    monkeypatch.delenv("IMAGEIO_FFMPEG_EXE")

    def none_found():
        raise RuntimeError("No ffmpeg exe could be found.")

    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", none_found)
    with pytest.raises(VideoUnavailableError, match="IMAGEIO_FFMPEG_EXE"):
        check_video_output(tmp_path / "clip.mp4")


def test_a_tiny_clip_is_written(start_scene, tmp_path: Path) -> None:
    pytest.importorskip("imageio_ffmpeg")
    from twin.robot.video import VideoRecorder

    path = tmp_path / "sub" / "clip.mp4"
    with VideoRecorder(start_scene, path, size=(64, 48), fps=10) as recorder:
        for _ in range(3):
            recorder.capture()
    assert recorder.frames == 3
    data = path.read_bytes()
    assert len(data) > 100 and data[4:8] == b"ftyp"  # an MP4 container
