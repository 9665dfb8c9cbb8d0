"""``benchmarks/game.py``: the move mix's categories, the recorded game's choice, a game folder's
state (done, to resume, new), the targets, its options, and a resumed run that plays nothing.

The pure parts run on crafted summaries and log records; one small real game (2 plies, oracle
perception and belief, depth 1) is marked slow.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("bench_game", ROOT / "benchmarks" / "game.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)

CONTRACT = ("plies", "undetected_perception_errors", "perception", "seed", "games", "move_mix",
            "timings", "game_time", "targets", "machine", "commit", "command", "settings")


def robot(ply, kind="slide", capture=False, code=None, grasps=(True,), halt=None, sim=6.0):
    """A robot ply's log record with what the benchmark and ``summarize`` read."""
    record = {"ply": ply, "side_kind": "robot",
              "move": {"kind": kind, "capture": capture, "code": code, "grasps": list(grasps)},
              "timing": {"search_s": 1.0, "execution_sim_s": sim, "simulated_s": sim,
                         "wall_s": 8.0}, "undetected_perception_error": False}
    if halt:
        record["halt"] = halt
    return record


def human(ply, undetected=False, halt=None):
    record = {"ply": ply, "side_kind": "human", "move": {"kind": "slide", "capture": False},
              "timing": {"detection_s": 0.1, "evaluation_s": 0.3, "simulated_s": 0.5,
                         "wall_s": 1.0}, "undetected_perception_error": undetected}
    if halt:
        record["halt"] = halt
    return record


def write_game(folder: Path, records, summary=None, settings=None):
    folder.mkdir(parents=True)
    (folder / "game.json").write_text(json.dumps(settings or {"seed": 0,
                                                              "perception": "oracle",
                                                              "depth": None}))
    (folder / "log.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    if summary is not None:
        (folder / "summary.json").write_text(json.dumps(summary))


# ---- the move mix ------------------------------------------------------------------------------

@pytest.mark.parametrize("move, category", [
    ({"kind": "capture", "capture": True, "code": "e4d5" + "01000"}, "captures"),
    ({"kind": "capture", "capture": True, "code": "g1f3" + "11000"}, "captures"),  # hop capture
    ({"kind": "en_passant", "capture": True, "code": "e5d6" + "01010"}, "captures"),
    ({"kind": "promotion", "capture": True, "code": "e7d8q" + "01001"}, "captures"),
    ({"kind": "castling", "capture": False, "code": "e1g1" + "00100"}, "castling"),
    ({"kind": "hop", "capture": False, "code": "g1f3" + "10000"}, "hops"),
    ({"kind": "slide", "capture": False, "code": "e2e4" + "00000"}, "slides"),
    ({"kind": "promotion", "capture": False, "code": "e7e8q" + "00001"}, "slides"),
    ({"kind": "promotion", "capture": False, "code": "e7e8n" + "10001"}, "hops"),
    ({"kind": "hop", "capture": False, "code": None}, "hops"),  # no code: the kind decides
    ({"kind": "slide", "capture": False}, "slides"),
])
def test_mix_category_is_exclusive_capture_first(move, category):
    assert bench.mix_category(move) == category


def test_move_mix_counts_robot_moves_beside_the_paper():
    records = [robot(1, "capture", True, "e4d5" + "01000"), human(2),
               robot(3, "en_passant", True, "e5d6" + "01010"), human(4),
               robot(5, "hop", False, "g1f3" + "10000"),
               robot(7, "castling", False, "e1g1" + "00100"),
               robot(9, "promotion", False, "a7a8q" + "00001")]
    mix = bench.move_mix(records)
    assert mix["robot_moves"] == 5
    assert mix["counts"] == {"captures": 2, "castling": 1, "hops": 1, "slides": 1}
    assert sum(mix["counts"].values()) == mix["robot_moves"]
    assert mix["per_49"]["captures"] == 19.6 and mix["fractions"]["hops"] == 0.2
    assert mix["en_passant"] == 1 and mix["promotions"] == 1
    assert mix["paper"]["counts"] == {"captures": 7, "castling": 1, "hops": 6, "slides": 35}
    assert sum(mix["paper"]["counts"].values()) == 49
    assert mix["paper"]["fractions"]["slides"] == round(35 / 49, 3)
    empty = bench.move_mix([human(1)])
    assert empty["robot_moves"] == 0 and empty["per_49"]["slides"] is None


# ---- the recorded game -------------------------------------------------------------------------

def test_recorded_game_prefers_a_full_game_without_a_halt():
    games = [{"seed": 0, "plies": 95, "halted": "a knight 11 mm off"},
             {"seed": 1, "plies": 80, "halted": None},
             {"seed": 2, "plies": 84, "halted": None},
             {"seed": 3, "plies": 84, "halted": None},
             {"seed": 4, "plies": None, "halted": None}]
    assert bench.recorded_game(games, 80)["seed"] == 2  # the longest full one, lowest seed
    assert bench.recorded_game(games, 90)["seed"] == 0  # none full: the longest game
    short = [{"seed": 0, "plies": 30, "halted": "x"}, {"seed": 1, "plies": 30, "halted": None}]
    assert bench.recorded_game(short, 80)["seed"] == 1  # equal length: the one without a halt
    # Among full games, one whose grasps all held before a longer one that failed a grasp.
    mixed = [{"seed": 1, "plies": 84, "halted": None, "grasps": 53, "grasps_ok": 52},
             {"seed": 2, "plies": 80, "halted": None, "grasps": 50, "grasps_ok": 50}]
    assert bench.recorded_game(mixed, 80)["seed"] == 2
    assert bench.recorded_game([{"seed": 4, "plies": None}], 80) is None
    assert bench.recorded_game([], 80) is None


# ---- a game folder's state ---------------------------------------------------------------------

def test_folder_state_new_resume_done(tmp_path):
    assert bench.folder_state(tmp_path / "absent", 80) == "new"
    (tmp_path / "empty").mkdir()
    assert bench.folder_state(tmp_path / "empty", 80) == "new"
    write_game(tmp_path / "killed", [human(1), robot(2)])
    assert bench.folder_state(tmp_path / "killed", 80) == "resume"
    write_game(tmp_path / "killed_early", [])
    assert bench.folder_state(tmp_path / "killed_early", 80) == "resume"
    write_game(tmp_path / "halted_unsummarized", [robot(1), human(2, halt="two moves")])
    assert bench.folder_state(tmp_path / "halted_unsummarized", 80) == "done"
    write_game(tmp_path / "full", [], {"plies": 80, "result": "*", "halted": None})
    assert bench.folder_state(tmp_path / "full", 80) == "done"
    write_game(tmp_path / "halted", [], {"plies": 12, "result": "*", "halted": "failed grasp"})
    assert bench.folder_state(tmp_path / "halted", 80) == "done"
    write_game(tmp_path / "mate", [], {"plies": 41, "result": "1-0", "halted": None})
    assert bench.folder_state(tmp_path / "mate", 80) == "done"
    write_game(tmp_path / "short", [], {"plies": 4, "result": "*", "halted": None})
    assert bench.folder_state(tmp_path / "short", 80) == "resume"  # extended to 80
    assert bench.folder_state(tmp_path / "short", 4) == "done"


def test_check_settings_refuses_another_game(tmp_path):
    write_game(tmp_path / "g", [], settings={"seed": 0, "perception": "oracle", "depth": 4})
    bench.check_settings(tmp_path / "g", {"seed": 0, "perception": "oracle", "depth": 4})
    with pytest.raises(bench.BenchError, match="perception='oracle', not 'models'"):
        bench.check_settings(tmp_path / "g", {"seed": 0, "perception": "models"})
    with pytest.raises(bench.BenchError, match="depth=4, not None"):
        bench.check_settings(tmp_path / "g", {"depth": None})


def test_game_entry_summarizes_a_log_without_summary(tmp_path):
    records = [robot(1, "capture", True, sim=5.0), human(2),
               robot(3, grasps=(True, False), halt="the grasp failed")]
    write_game(tmp_path / "seed_7", records)
    entry = bench.game_entry(7, tmp_path / "seed_7", 80, {"wall_s": 12.0, "error": None})
    assert entry["seed"] == 7 and entry["plies"] == 3 and entry["halted"] == "the grasp failed"
    assert entry["grasps"] == 3 and entry["grasps_ok"] == 2 and entry["captures"] == 1
    assert entry["reached_plies"] is False and entry["wall_s"] == 12.0
    assert entry["simulated_s_per_ply"] == round((5.0 + 0.5 + 6.0) / 3, 3)
    assert entry["wall_s_logged"] == 17.0
    assert "paper" not in entry
    assert bench.targets(entry, 80) == {"plies_reached": False,
                                        "zero_undetected_perception_errors": True,
                                        "grasps_all_ok": False, "met": False}


def test_targets_need_plies_no_undetected_error_and_every_grasp():
    good = {"plies": 80, "halted": None, "undetected_perception_errors": 0, "grasps": 40,
            "grasps_ok": 40}
    assert bench.targets(good, 80)["met"] is True
    assert bench.targets({**good, "undetected_perception_errors": 1}, 80)["met"] is False
    assert bench.targets({**good, "grasps_ok": 39}, 80)["grasps_all_ok"] is False
    assert bench.targets({**good, "halted": "x"}, 80)["plies_reached"] is False
    assert bench.targets(good, 81)["met"] is False
    assert bench.targets({"plies": None, "halted": None}, 80)["met"] is False


def test_game_time_against_the_real_games_estimate():
    games = [{"seed": 0, "plies": 80, "simulated_s": 240.0, "robot_moves": 40},
             {"seed": 1, "plies": 20, "simulated_s": 60.0, "robot_moves": 10}]
    time = bench.game_time(games)
    assert time["twin"]["per_ply_s"] == 3.0 and time["twin"]["per_robot_move_s"] == 6.0
    assert time["paper_estimate"]["game_s"] == round(49 * (7.33 + 1 + 1 + 5), 1)
    assert "estimate" in time["note"]


# ---- options and the resumed run ---------------------------------------------------------------

@pytest.mark.parametrize("argv, message", [
    (["--seeds", "0,x"], "comma list of integers"),
    (["--seeds", "1,1"], "distinct"),
    (["--plies", "0"], "positive integer"),
    (["--perception", "camera"], "invalid choice"),
    (["--extra=--seed 3"], "must not set --seed"),
])
def test_bad_options_are_one_line_exit_2(argv, message, capsys):
    with pytest.raises(SystemExit) as stop:
        bench.parse_args(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_options_build_the_play_command(tmp_path):
    args = bench.parse_args(["--seeds", "3,1", "--depth", "6", "--human-elo", "1800",
                             "--extra=--belief truth"])
    assert args.seeds == [3, 1] and args.perception == "models" and args.plies == 80
    command = bench.play_command(args, 3, tmp_path / "seed_3", resume=True)
    assert command[:4] == [sys.executable, "-m", "twin.cli", "play"]
    text = " ".join(command)
    for part in ("--plies 80", "--seed 3", "--perception models", "--depth 6",
                 "--human-elo 1800", "--belief truth", f"--out {tmp_path / 'seed_3'}"):
        assert part in text
    assert command[-1] == "--resume"
    assert "--resume" not in bench.play_command(args, 3, tmp_path, resume=False)


def test_done_games_are_read_not_replayed(tmp_path, monkeypatch):
    from twin.game.record import summarize

    settings = {"seed": 0, "perception": "oracle", "depth": None}
    records = [robot(i, "capture" if i == 5 else "slide", i == 5) if i % 2 else human(i)
               for i in range(1, 7)]
    write_game(tmp_path / "games" / "seed_0", records,
               summarize(records, settings, "*", None), settings)
    monkeypatch.setattr(bench, "play_command", lambda *a, **k: pytest.fail("replayed"))
    out = tmp_path / "game.json"
    argv = ["--seeds", "0", "--plies", "6", "--perception", "oracle",
            "--games-dir", str(tmp_path / "games"), "--out", str(out)]
    assert bench.main(argv) == 0
    data = json.loads(out.read_text())
    assert set(CONTRACT) <= set(data)
    assert data["seed"] == 0 and data["plies"] == 6 and data["perception"] == "oracle"
    assert data["undetected_perception_errors"] == 0
    assert data["games"][0]["state"] == "done" and data["games"][0]["reached_plies"] is True
    assert data["move_mix"]["counts"] == {"captures": 1, "castling": 0, "hops": 0, "slides": 2}
    assert data["timings"]["robot_move_s"] == {"twin": 6.0, "paper": 7.33}
    assert data["targets"]["all_met"] is True
    assert bench.main([*argv[:5], "models", *argv[6:]]) == 2  # not the folder's game


@pytest.mark.slow
def test_a_real_two_ply_game(tmp_path):
    out = tmp_path / "game.json"
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "game.py"), "--seeds", "0",
                           "--plies", "2", "--perception", "oracle", "--depth", "1",
                           "--extra=--belief truth --no-gestures", "--games-dir",
                           str(tmp_path / "games"), "--out", str(out)],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr
    data = json.loads(out.read_text())
    assert set(CONTRACT) <= set(data)
    assert data["plies"] == 2 and data["perception"] == "oracle" and data["seed"] == 0
    assert data["undetected_perception_errors"] == 0
    assert data["games"][0]["robot_moves"] == 1 and data["move_mix"]["robot_moves"] == 1
    assert data["targets"]["per_seed"]["0"]["met"] is True
    assert (tmp_path / "games" / "seed_0" / "summary.json").is_file()
