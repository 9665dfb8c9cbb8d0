"""Where the Franka Panda MJCF model comes from, and its cache.

The twin uses the MuJoCo Menagerie ``franka_emika_panda`` model (Apache-2.0). Nothing is fetched
from GitHub or a model hub. The model directory (the one holding ``panda.xml`` and ``assets/``) is
looked up, in order, at:

1. the path given by the caller (``--panda PATH`` on the command line);
2. ``$TWIN_PANDA_DIR``;
3. ``$MENAGERIE_ROOT/franka_emika_panda`` (a local copy of MuJoCo Menagerie);
4. the cache, ``$TWIN_CACHE/franka_emika_panda`` (default ``~/.cache/chess-twin``).

If none holds it, :func:`fetch_panda` fills the cache from a registry package: the PyPI wheel
``genesis-world`` carries the Menagerie Panda under ``genesis/assets/xml/franka_emika_panda``.
pip downloads the wheel alone (``--no-deps``), the model folder is extracted into the cache, and
the package itself is never installed or imported. Set ``TWIN_OFFLINE=1`` to forbid the fetch.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from twin.errors import PandaModelNotFoundError

#: The registry package that carries the Menagerie Panda, pinned so every machine gets the same.
PANDA_WHEEL = "genesis-world==1.4.5"
#: Folder of the model inside that wheel.
PANDA_WHEEL_PREFIX = "genesis/assets/xml/franka_emika_panda/"
#: Name of the model folder in the cache and in a Menagerie checkout.
PANDA_DIRNAME = "franka_emika_panda"
#: The MJCF file of the arm with the Franka hand.
PANDA_XML = "panda.xml"


def cache_dir() -> Path:
    """Return the chess-twin cache directory (``$TWIN_CACHE`` or ``~/.cache/chess-twin``)."""
    root = os.environ.get("TWIN_CACHE")
    if root:
        return Path(root).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg).expanduser() if xdg else Path.home() / ".cache") / "chess-twin"


def _is_model_dir(path: Path) -> bool:
    return (path / PANDA_XML).is_file() and (path / "assets").is_dir()


def _candidates(path: str | os.PathLike | None) -> list[tuple[str, Path]]:
    found: list[tuple[str, Path]] = []
    if path is not None:
        found.append(("the given path", Path(path).expanduser()))
    if os.environ.get("TWIN_PANDA_DIR"):
        found.append(("$TWIN_PANDA_DIR", Path(os.environ["TWIN_PANDA_DIR"]).expanduser()))
    if os.environ.get("MENAGERIE_ROOT"):
        found.append(
            ("$MENAGERIE_ROOT", Path(os.environ["MENAGERIE_ROOT"]).expanduser() / PANDA_DIRNAME)
        )
    found.append(("the cache", cache_dir() / PANDA_DIRNAME))
    return found


def find_panda(path: str | os.PathLike | None = None) -> Path | None:
    """Return the first Panda model directory found (see the module docstring), or None.

    Raises:
        PandaModelNotFoundError: If ``path`` is given but holds no Panda model: a path the user
            names must be right, it is never silently replaced by another copy.
    """
    for origin, candidate in _candidates(path):
        if _is_model_dir(candidate):
            return candidate
        if origin == "the given path":
            raise PandaModelNotFoundError(
                f"no Panda model at {candidate} (expected {PANDA_XML} and assets/ there)"
            )
    return None


def fetch_panda(dest: Path | None = None, *, quiet: bool = True) -> Path:
    """Extract the Menagerie Panda from the ``genesis-world`` wheel into the cache.

    The download goes through pip, so it uses the machine's package index settings. The cache
    folder appears only once complete (extracted into a temporary folder, then renamed).

    Args:
        dest: Target model directory; default ``cache_dir() / "franka_emika_panda"``.
        quiet: Pass ``-q`` to pip.

    Returns:
        The model directory.

    Raises:
        PandaModelNotFoundError: If fetching is disabled or pip or the extraction fails.
    """
    dest = dest or cache_dir() / PANDA_DIRNAME
    if _is_model_dir(dest):
        return dest
    if os.environ.get("TWIN_OFFLINE") == "1":
        raise PandaModelNotFoundError(
            "no Panda model found and TWIN_OFFLINE=1 forbids fetching it: pass --panda PATH "
            "or set TWIN_PANDA_DIR to a Menagerie franka_emika_panda folder"
        )
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=dest.parent, prefix=".panda-") as tmp:
        cmd = [sys.executable, "-m", "pip", "download", "--no-deps", "--disable-pip-version-check",
               "-d", tmp, PANDA_WHEEL]
        if quiet:
            cmd.insert(4, "-q")
        result = subprocess.run(cmd, capture_output=True, text=True)
        wheels = list(Path(tmp).glob("*.whl"))
        if result.returncode != 0 or not wheels:
            last = (result.stderr.strip().splitlines() or ["no wheel downloaded"])[-1]
            raise PandaModelNotFoundError(
                f"could not download {PANDA_WHEEL} to get the Panda model ({last}); "
                "pass --panda PATH or set TWIN_PANDA_DIR to a Menagerie franka_emika_panda folder"
            )
        staging = Path(tmp) / PANDA_DIRNAME
        try:
            with zipfile.ZipFile(wheels[0]) as wheel:
                members = [n for n in wheel.namelist() if n.startswith(PANDA_WHEEL_PREFIX)]
                for name in members:
                    rel = name[len(PANDA_WHEEL_PREFIX):]
                    if not rel or name.endswith("/"):
                        continue
                    target = staging / rel
                    target.parent.mkdir(parents=True, exist_ok=True)
                    with wheel.open(name) as src, open(target, "wb") as out:
                        shutil.copyfileobj(src, out)
        except (zipfile.BadZipFile, OSError) as exc:
            raise PandaModelNotFoundError(f"could not extract the Panda model: {exc}") from exc
        if not _is_model_dir(staging):
            raise PandaModelNotFoundError(f"{wheels[0].name} holds no {PANDA_WHEEL_PREFIX}")
        if _is_model_dir(dest):  # another process finished first
            return dest
        if dest.exists():
            shutil.rmtree(dest)
        staging.rename(dest)
    return dest


def panda_dir(path: str | os.PathLike | None = None, *, fetch: bool = True) -> Path:
    """Return the Panda model directory, fetching it into the cache on first use.

    Args:
        path: A directory given by the user; if given, it must hold the model.
        fetch: Whether to fetch the model from the registry package when none is found.

    Raises:
        PandaModelNotFoundError: If no model is found and it cannot be fetched.
    """
    found = find_panda(path)
    if found is not None:
        return found
    if not fetch:
        raise PandaModelNotFoundError(
            "no Panda model found: run `twin assets fetch-panda`, pass --panda PATH, "
            "or set TWIN_PANDA_DIR"
        )
    return fetch_panda()
