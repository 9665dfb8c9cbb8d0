"""Tests of twin.assets.panda: where the Panda model is looked up; no fetch when offline."""

import pytest

from twin.assets import panda
from twin.errors import PandaModelNotFoundError


def _fake_model(path):
    (path / "assets").mkdir(parents=True)
    (path / "panda.xml").write_text("<mujoco/>")
    return path


@pytest.fixture
def clean_env(monkeypatch, tmp_path):
    for name in ("TWIN_PANDA_DIR", "MENAGERIE_ROOT"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("TWIN_CACHE", str(tmp_path / "cache"))
    return monkeypatch


def test_lookup_order_given_path_then_env_then_menagerie_then_cache(clean_env, tmp_path):
    cached = _fake_model(tmp_path / "cache" / panda.PANDA_DIRNAME)
    assert panda.find_panda() == cached
    menagerie = _fake_model(tmp_path / "menagerie" / panda.PANDA_DIRNAME)
    clean_env.setenv("MENAGERIE_ROOT", str(tmp_path / "menagerie"))
    assert panda.find_panda() == menagerie
    env = _fake_model(tmp_path / "env")
    clean_env.setenv("TWIN_PANDA_DIR", str(env))
    assert panda.find_panda() == env
    given = _fake_model(tmp_path / "given")
    assert panda.find_panda(given) == given


def test_a_wrong_given_path_is_an_error_not_a_fallback(clean_env, tmp_path):
    _fake_model(tmp_path / "cache" / panda.PANDA_DIRNAME)
    with pytest.raises(PandaModelNotFoundError, match="no Panda model at"):
        panda.find_panda(tmp_path / "missing")


def test_offline_without_a_model_says_how_to_get_one(clean_env):
    clean_env.setenv("TWIN_OFFLINE", "1")
    with pytest.raises(PandaModelNotFoundError, match="TWIN_OFFLINE=1"):
        panda.panda_dir()
    with pytest.raises(PandaModelNotFoundError, match="fetch-panda"):
        panda.panda_dir(fetch=False)
