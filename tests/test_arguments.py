"""Tests of twin.arguments: the argument types and output checks every subcommand shares."""

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest

from twin import arguments
from twin.errors import OutputError


def test_positive_int_takes_whole_numbers_from_one():
    assert arguments.positive_int("1") == 1 and arguments.positive_int("42") == 42
    for bad, needle in (("0", "at least 1"), ("-3", "at least 1"), ("2.5", "whole number"),
                        ("x", "whole number")):
        with pytest.raises(argparse.ArgumentTypeError, match=needle):
            arguments.positive_int(bad)


def test_non_negative_float_takes_finite_numbers_from_zero():
    assert arguments.non_negative_float("0") == 0.0
    assert arguments.non_negative_float("2.5") == 2.5
    for bad in ("-0.1", "nan", "inf", "x"):
        with pytest.raises(argparse.ArgumentTypeError):
            arguments.non_negative_float(bad)


def test_the_panda_option_defaults_to_none():
    parser = argparse.ArgumentParser()
    arguments.add_panda_argument(parser)
    assert parser.parse_args([]).panda is None
    assert parser.parse_args(["--panda", "/x"]).panda == "/x"


def test_check_writable_accepts_new_files_in_new_folders(tmp_path):
    arguments.check_writable(tmp_path / "a" / "b" / "out.png")
    arguments.check_writable(tmp_path / "out.png")
    assert list(tmp_path.iterdir()) == []  # a check creates nothing


def test_check_writable_refuses_a_folder_and_a_path_under_a_file(tmp_path):
    with pytest.raises(OutputError, match="it is a directory"):
        arguments.check_writable(tmp_path)
    blocker = tmp_path / "file"
    blocker.write_text("kept")
    with pytest.raises(OutputError, match="not a writable directory"):
        arguments.check_writable(blocker / "out.png")
    assert blocker.read_text() == "kept"


def test_check_writable_dir_accepts_new_and_existing_folders(tmp_path):
    arguments.check_writable_dir(tmp_path)
    arguments.check_writable_dir(tmp_path / "new" / "deeper")
    assert list(tmp_path.iterdir()) == []


def test_check_writable_dir_refuses_a_file_and_a_folder_under_a_file(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("kept")
    with pytest.raises(OutputError, match="it is a file"):
        arguments.check_writable_dir(blocker)
    with pytest.raises(OutputError, match="not a writable folder"):
        arguments.check_writable_dir(blocker / "scene")
    assert blocker.read_text() == "kept"


def test_write_json_creates_the_folder_and_names_a_failure(tmp_path):
    out = tmp_path / "reports" / "r.json"
    arguments.write_json(out, {"a": 1})
    assert out.read_text() == json.dumps({"a": 1}, indent=2) + "\n"
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OutputError, match="cannot write"):
        arguments.write_json(blocker / "r.json", {})


def test_importing_the_helpers_loads_no_heavy_library():
    code = ("import sys, twin.arguments\n"
            "print([m for m in ('mujoco', 'torch', 'cv2', 'trimesh', 'numpy') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         timeout=60)
    assert out.stdout.strip() == "[]"


def test_numbers_for_seeds_and_rates():
    import argparse

    from twin.arguments import non_negative_int, positive_float

    assert non_negative_int("0") == 0 and positive_float("1e-3") == 1e-3
    for parse, text in ((non_negative_int, "-1"), (non_negative_int, "1.5"),
                        (positive_float, "0"), (positive_float, "nan"), (positive_float, "-2")):
        with pytest.raises(argparse.ArgumentTypeError):
            parse(text)


def test_writability_is_tried_for_real(tmp_path):
    """``os.access`` says yes to root on /sys; a real probe does not, and leaves nothing."""
    from twin.arguments import can_create_in, check_writable, check_writable_dir
    from twin.errors import OutputError

    assert can_create_in(tmp_path) and list(tmp_path.iterdir()) == []
    if Path("/sys").is_dir():
        assert not can_create_in(Path("/sys"))
        with pytest.raises(OutputError, match="not a writable"):
            check_writable("/sys/clip.png")
    with pytest.raises(OutputError, match="too long"):
        check_writable(tmp_path / ("x" * 300 + ".png"))
    with pytest.raises(OutputError, match="too long"):
        check_writable_dir(tmp_path / ("x" * 300))
