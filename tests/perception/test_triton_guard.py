"""The guard that keeps triton out of a process that rendered through Mesa
(twin.perception.triton_guard)."""

from __future__ import annotations

import io
import sys

from twin.perception import triton_guard


def _maps(text: str):
    return lambda *args, **kwargs: io.StringIO(text)


def test_triton_is_blocked_once_mesas_llvm_is_mapped(monkeypatch):
    monkeypatch.delitem(sys.modules, "triton", raising=False)
    monkeypatch.setattr(triton_guard, "open", _maps("7f00 r-xp /usr/lib/libLLVM-15.so.1\n"),
                        raising=False)
    triton_guard.keep_triton_off_mesa_llvm()
    assert "triton" in sys.modules and sys.modules["triton"] is None


def test_without_mesas_llvm_triton_is_left_alone(monkeypatch):
    monkeypatch.delitem(sys.modules, "triton", raising=False)
    monkeypatch.setattr(triton_guard, "open", _maps("7f00 r-xp /usr/lib/libc.so.6\n"),
                        raising=False)
    triton_guard.keep_triton_off_mesa_llvm()
    assert "triton" not in sys.modules


def test_a_triton_already_imported_is_not_touched(monkeypatch):
    marker = object()
    monkeypatch.setitem(sys.modules, "triton", marker)
    monkeypatch.setattr(triton_guard, "open", _maps("libLLVM\n"), raising=False)
    triton_guard.keep_triton_off_mesa_llvm()
    assert sys.modules["triton"] is marker


def test_no_proc_maps_is_no_clash(monkeypatch):
    def no_file(*args, **kwargs):
        raise OSError("no /proc")

    monkeypatch.delitem(sys.modules, "triton", raising=False)
    monkeypatch.setattr(triton_guard, "open", no_file, raising=False)
    triton_guard.keep_triton_off_mesa_llvm()
    assert "triton" not in sys.modules
