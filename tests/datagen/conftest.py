"""Session fixtures of the datagen tests: two small data sets, made once and only read (copy
one with ``shutil.copytree`` before damaging it)."""

from __future__ import annotations

from pathlib import Path

import pytest

from datagen_sets import LABELLED, SMALL, TINY


@pytest.fixture(scope="session")
def labelled(tmp_path_factory) -> Path:
    """LABELLED (6 images at 960 x 540, 3 shards), made in this process."""
    from twin.datagen.run import generate

    folder = tmp_path_factory.mktemp("datagen") / "labelled"
    report = generate(folder, LABELLED, workers=0, progress=False)
    assert report.made == 6 and report.shards == 3
    return folder


@pytest.fixture(scope="session")
def small_set(tmp_path_factory) -> Path:
    """SMALL (4 images at 320 x 180 with depth, 2 shards), made by one worker process."""
    from twin.datagen.run import generate

    folder = tmp_path_factory.mktemp("datagen") / "small"
    report = generate(folder, SMALL, workers=1, progress=False)
    assert report.made == 4 and report.shards == 2
    return folder


@pytest.fixture(scope="session")
def tiny_set(tmp_path_factory) -> Path:
    """TINY (5 images at 160 x 90, 3 shards), made in this process: what Ray and the parts of a
    job array must reproduce byte for byte."""
    from twin.datagen.run import generate

    folder = tmp_path_factory.mktemp("datagen") / "tiny"
    report = generate(folder, TINY, workers=0, progress=False)
    assert report.made == 5 and report.shards == 3
    return folder


@pytest.fixture(scope="session")
def pool_scene():
    """The generator's pool scene (props, arm at the ready view), 160 x 90 off-screen buffer."""
    from twin.datagen.sample import build_pool_scene
    from twin.datagen.settings import GenerationConfig

    return build_pool_scene(GenerationConfig(positions=1, width=160, height=90))
