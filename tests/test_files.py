"""Tests of twin.files: SHA-256 of a file, and the one atomic write (bytes, writer, JSON)."""

import errno
import hashlib
import json
import os

import pytest

from twin import files


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if ".tmp-" in p.name)


def test_sha256_is_hashlibs_over_the_whole_file(tmp_path):
    data = os.urandom(3 * (1 << 20) + 17)  # more than one 1 MiB block
    path = tmp_path / "blob"
    path.write_bytes(data)
    assert files.sha256_file(path) == hashlib.sha256(data).hexdigest()
    (tmp_path / "empty").write_bytes(b"")
    assert files.sha256_file(tmp_path / "empty") == hashlib.sha256(b"").hexdigest()


def test_write_atomic_writes_bytes_and_replaces_the_old_file(tmp_path):
    path = tmp_path / "out.bin"
    path.write_bytes(b"old")
    assert files.write_atomic(path, b"new") == path
    assert path.read_bytes() == b"new"
    assert _leftovers(tmp_path) == []


def test_write_atomic_hands_a_writer_the_temporary_path(tmp_path):
    seen = []

    def writer(tmp):
        seen.append(tmp)
        tmp.write_text("by the writer")

    path = tmp_path / "out.txt"
    files.write_atomic(path, writer, fsync=False)
    assert path.read_text() == "by the writer"
    assert seen == [files.temp_path(path)] and seen[0].parent == tmp_path
    assert seen[0].name.startswith(".") and str(os.getpid()) in seen[0].name


def test_a_writer_that_raises_leaves_the_old_file_and_no_temporary_file(tmp_path):
    path = tmp_path / "out.txt"
    path.write_text("old")

    def broken(tmp):
        tmp.write_text("half")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OSError) as info:
        files.write_atomic(path, broken)
    assert files.is_disk_full(info.value)
    assert path.read_text() == "old"
    assert _leftovers(tmp_path) == []

    # An interrupt (not an OSError) cleans up the same way, and nothing appears where none was.
    def interrupted(tmp):
        tmp.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        files.write_atomic(tmp_path / "new.txt", interrupted)
    assert not (tmp_path / "new.txt").exists() and _leftovers(tmp_path) == []


def test_is_disk_full_reads_the_errno_or_hdf5s_text():
    assert files.is_disk_full(OSError(errno.ENOSPC, "No space left on device"))
    hdf5 = f"Can't write data (file write failed: errno = {errno.ENOSPC}, error message = x)"
    assert files.is_disk_full(OSError(hdf5))
    assert not files.is_disk_full(OSError(errno.EACCES, "Permission denied"))


def test_write_json_atomic_ends_with_a_newline_and_reads_back(tmp_path):
    values = {"b": [1, 2.5, None], "a": "ü"}
    path = files.write_json_atomic(tmp_path / "v.json", values, sort_keys=True)
    text = path.read_text()
    assert text.endswith("}\n") and json.loads(text) == values
    assert text.index('"a"') < text.index('"b"')  # sorted
    files.write_json_atomic(path, [1], indent=None)
    assert path.read_text() == "[1]\n"
