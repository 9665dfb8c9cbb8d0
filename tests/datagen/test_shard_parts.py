"""Job-array parts (twin.datagen.parts, twin.datagen.merge, ``--shard I/N`` and ``twin datagen
merge``): two parts and a merge make the local run's data set, in one shared folder or two; a
part resumes only its own shards; bad input is one line and loses nothing."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from twin.cli import main
from twin.datagen.manifest import MANIFEST
from twin.datagen.shards import shard_name

from datagen_sets import error_line, manifest_without_runs, shard_bytes

pytestmark = pytest.mark.slow

#: TINY's options: 5 images in 3 shards; part 0/2 makes shards 0 and 2, part 1/2 shard 1.
OPTIONS = ["--positions", "5", "--seed", "3", "--width", "160", "--height", "90",
           "--shard-size", "2", "--workers", "0", "--no-progress"]


def _fail(capsys, *args: str) -> str:
    assert main(["datagen", *args]) == 2
    return error_line(capsys)


@pytest.fixture(scope="module")
def shared(tmp_path_factory, tiny_set) -> Path:
    """TINY's two parts, made by two part runs into one folder, not merged (only read)."""
    folder = tmp_path_factory.mktemp("parts") / "shared"
    for part in ("0/2", "1/2"):
        assert main(["datagen", *OPTIONS, "--shard", part, "--out", str(folder)]) == 0
    return folder


def _copy_part(shared: Path, part: int, to: Path) -> Path:
    """Copy one part (its manifest and shards) out of the shared folder, as if made apart."""
    to.mkdir()
    shutil.copy2(shared / f"part_{part}_of_2.json", to)
    for k in range(part, 3, 2):
        shutil.copy2(shared / shard_name(k), to)
    return to


def test_two_parts_and_a_merge_make_the_local_run(tiny_set, shared, tmp_path, capsys):
    part0 = json.loads((shared / "part_0_of_2.json").read_text())
    assert part0["part"] == [0, 2] and part0["complete"]
    assert [s["file"] for s in part0["shards"] if "sha256" in s] == [shard_name(0), shard_name(2)]
    assert not (shared / MANIFEST).exists()

    joined = tmp_path / "joined"
    shutil.copytree(shared, joined)
    capsys.readouterr()
    assert main(["datagen", "merge", str(joined)]) == 0
    assert "5 samples in 3 shards, joined from 2 parts" in capsys.readouterr().out
    assert shard_bytes(joined) == shard_bytes(tiny_set)
    assert manifest_without_runs(joined) == manifest_without_runs(tiny_set)
    assert sorted(p.name for p in joined.iterdir()) == sorted(p.name for p in tiny_set.iterdir())
    runs = json.loads((joined / MANIFEST).read_text())["runs"]
    assert [r["part"] for r in runs] == ["0/2", "1/2"] and [r["made"] for r in runs] == [3, 2]
    assert main(["datagen", "inspect", "--verify", str(joined)]) == 0

    # the parts in two folders of their own, joined into a third: copied, the sources untouched
    a, b = _copy_part(shared, 0, tmp_path / "a"), _copy_part(shared, 1, tmp_path / "b")
    out = tmp_path / "out"
    assert main(["datagen", "merge", str(a), str(b), "--out", str(out)]) == 0
    assert shard_bytes(out) == shard_bytes(tiny_set)
    assert manifest_without_runs(out) == manifest_without_runs(tiny_set)
    assert (a / "part_0_of_2.json").exists() and not (a / MANIFEST).exists()


def test_a_part_resumes_only_its_own_shards(tiny_set, shared, tmp_path, capsys):
    folder = tmp_path / "part"
    shutil.copytree(shared, folder)
    (folder / shard_name(2)).unlink()  # killed before its last shard
    mine, theirs = folder / f".{shard_name(2)}.tmp-99999", folder / f".{shard_name(1)}.tmp-99999"
    mine.write_bytes(b"half")
    theirs.write_bytes(b"part 1 is writing this")  # another array task, still running

    line = _fail(capsys, *OPTIONS, "--shard", "0/2", "--out", str(folder))
    assert "already holds part 0/2 (unfinished: 1 of 2 shards)" in line
    assert main(["datagen", "--shard", "0/2", "--resume", "--out", str(folder), "--workers", "0",
                 "--no-progress"]) == 0
    assert "1 images in 1 of 2 shards still to make" in capsys.readouterr().err
    assert (folder / shard_name(2)).read_bytes() == (tiny_set / shard_name(2)).read_bytes()
    assert not mine.exists() and theirs.read_bytes() == b"part 1 is writing this"
    assert json.loads((folder / "part_0_of_2.json").read_text())["complete"]


def test_bad_input_is_one_line_and_loses_nothing(shared, tmp_path, capsys):
    new = str(tmp_path / "new")
    assert "part 2 of 2 does not exist" in _fail(capsys, *OPTIONS, "--shard", "2/2", "--out", new)
    assert "expected I/N" in _fail(capsys, *OPTIONS, "--shard", "half", "--out", new)
    assert "only 3 shards" in _fail(capsys, *OPTIONS, "--shard", "0/4", "--out", new)
    assert not Path(new).exists()

    a = _copy_part(shared, 0, tmp_path / "a")
    before = {p.name: p.read_bytes() for p in a.iterdir()}
    assert "split into 2" in _fail(capsys, *OPTIONS, "--shard", "0/3", "--out", str(a))
    assert "seed: 3 there, 4 asked" in _fail(capsys, *OPTIONS, "--seed", "4", "--shard", "1/2",
                                             "--out", str(a))
    assert "holds no part_1_of_2.json" in _fail(capsys, "--shard", "1/2", "--resume", "--out",
                                                str(a))
    assert "part 1/2 is missing" in _fail(capsys, "merge", str(a))
    assert {p.name: p.read_bytes() for p in a.iterdir()} == before  # nothing written, none lost

    b = _copy_part(shared, 1, tmp_path / "b")
    values = json.loads((b / "part_1_of_2.json").read_text())
    values["config"]["seed"] = 4
    (b / "part_1_of_2.json").write_text(json.dumps(values))
    assert "part 1/2 in" in _fail(capsys, "merge", str(a), str(b), "--out", str(tmp_path / "m"))
    assert "needs --out" in _fail(capsys, "merge", str(a), str(b))

    broken = tmp_path / "broken"
    shutil.copytree(a, broken)
    data = bytearray((broken / shard_name(2)).read_bytes())
    data[len(data) // 2] ^= 0xFF
    (broken / shard_name(2)).write_bytes(bytes(data))
    line = _fail(capsys, "merge", str(broken), str(_copy_part(shared, 1, tmp_path / "b2")),
                 "--out", str(tmp_path / "m"))
    assert f"damaged shard {broken / shard_name(2)}" in line and "--shard 0/2 --resume" in line
    (broken / shard_name(2)).unlink()
    assert "unfinished (1 of 2 shards)" in _fail(capsys, "merge", str(broken), str(tmp_path / "b2"),
                                                 "--out", str(tmp_path / "m"))
    assert not (tmp_path / "m").exists()


def test_a_merge_stopped_before_its_cleanup_finishes_when_run_again(shared, tmp_path, capsys):
    folder = tmp_path / "stopped"
    shutil.copytree(shared, folder)
    line = _fail(capsys, "--resume", "--out", str(folder), "--workers", "0", "--no-progress")
    assert "holds job-array parts" in line and "twin datagen merge" in line
    assert main(["datagen", "merge", str(folder)]) == 0
    manifest = (folder / MANIFEST).read_bytes()
    for part in ("0", "1"):  # as if killed after writing manifest.json, before the cleanup
        shutil.copy2(shared / f"part_{part}_of_2.json", folder)
    capsys.readouterr()
    assert main(["datagen", "merge", str(folder)]) == 0
    assert "5 samples in 3 shards" in capsys.readouterr().out
    assert (folder / MANIFEST).read_bytes() == manifest
    assert not list(folder.glob("part_*_of_2.json"))
