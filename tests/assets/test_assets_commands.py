"""Tests of twin.assets.commands: ``twin assets info`` and ``twin assets fetch-panda``.

(Named with its package: several packages have a commands module.)
"""

import json
import os
import subprocess
import sys
from pathlib import Path

from twin.cli import EXIT_BROKEN_PIPE, EXIT_ERROR, main

REPO = Path(__file__).resolve().parents[2]


def test_assets_info_prints_the_board_and_each_piece(capsys):
    assert main(["assets", "info"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("board 480 mm, squares 50 mm, markers")
    assert "DICT_4X4_50, 25 mm" in lines[0]
    assert [line.split()[0] for line in lines[1:]] == ["pawn", "knight", "bishop", "rook",
                                                       "queen", "king"]
    assert "height  40.0 mm" in lines[1] and "base  20.0 mm" in lines[1]


def test_fetch_panda_prints_the_model_folder(capsys):
    assert main(["assets", "fetch-panda"]) == 0
    folder = Path(capsys.readouterr().out.strip())
    assert (folder / "panda.xml").is_file()


def test_fetch_panda_refuses_a_wrong_given_folder(tmp_path, capsys):
    assert main(["assets", "fetch-panda", "--panda", str(tmp_path / "nowhere")]) == EXIT_ERROR
    err = capsys.readouterr().err
    assert err.startswith("twin: error: no Panda model at") and err.count("\n") == 1


def test_a_reader_that_closes_the_pipe_early_gets_no_traceback():
    """``twin assets info | head -1`` with the reader gone before the first write: the command
    ends quietly with EXIT_BROKEN_PIPE (141, as SIGPIPE would) and writes nothing to stderr."""
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before the command writes a byte
    try:
        done = subprocess.run([sys.executable, "-m", "twin.cli", "assets", "info", "--json"],
                              stdout=write_end, stderr=subprocess.PIPE, text=True, cwd=REPO,
                              timeout=120)
    finally:
        os.close(write_end)
    assert done.stderr == ""
    assert done.returncode == EXIT_BROKEN_PIPE == 141


def test_the_json_is_the_info_module_s_summary(capsys):
    from twin.assets.info import assets_info

    assert main(["assets", "info", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == assets_info()
