"""Checking a USD output path before any work (no MuJoCo, no pxr: a bad path is reported first).

A USD *layer* (``--usd``) is ``.usd`` (binary crate), ``.usdc`` (binary) or ``.usda`` (text),
and its textures go into a folder beside it (:func:`texture_folder`); a *package* (``--usdz``)
is one zip file with the textures inside. Missing parent folders are created, as for every
other output of the command line.
"""

from __future__ import annotations

import os
from pathlib import Path

from twin.arguments import check_writable
from twin.errors import OutputError
from twin.scenes.errors import UsdError

#: Suffixes of a USD layer; pxr picks the format from the suffix.
LAYER_SUFFIXES = (".usd", ".usda", ".usdc")
#: Suffix of a USD package.
PACKAGE_SUFFIX = ".usdz"


def texture_folder(path: str | os.PathLike) -> Path:
    """The folder a layer's textures are written into: ``OUT_textures`` beside ``OUT.usd``, so
    that two scenes in one folder keep theirs apart."""
    out = Path(path)
    return out.with_name(f"{out.stem}_textures")


def check_usd_output(path: str | os.PathLike, option: str = "--usd", *,
                     package: bool = False) -> Path:
    """Check a layer's path (``option`` names it in the message); return it.

    Args:
        path: The file to write.
        option: The option that named it.
        package: Accept a ``.usdz`` package too (an option that writes either).

    Raises:
        UsdError: If the suffix is not one of :data:`LAYER_SUFFIXES` (or ``.usdz``, if allowed).
        twin.errors.OutputError: If the file cannot be created (see
            :func:`twin.arguments.check_writable`), or its texture folder's name is a file's.
    """
    out = Path(path)
    if package and out.suffix.lower() == PACKAGE_SUFFIX:
        return check_usdz_output(out, option)
    if out.suffix.lower() == PACKAGE_SUFFIX:
        raise UsdError(f"{option} writes a USD layer (.usd, .usda, .usdc); for a package with "
                       f"the textures inside use --usdz, got {str(out)!r}")
    if out.suffix.lower() not in LAYER_SUFFIXES:
        raise UsdError(f"{option} must name a {', '.join(LAYER_SUFFIXES)} file, got {str(out)!r}")
    check_writable(out)
    textures = texture_folder(out)
    if textures.exists() and not textures.is_dir():
        raise OutputError(f"cannot write {out}'s textures into {textures}: it is a file")
    return out


def check_usdz_output(path: str | os.PathLike, option: str = "--usdz") -> Path:
    """Check a package's path; return it.

    Raises:
        UsdError: If the suffix is not ``.usdz``.
        twin.errors.OutputError: If the file cannot be created.
    """
    out = Path(path)
    if out.suffix.lower() != PACKAGE_SUFFIX:
        raise UsdError(f"{option} must name a {PACKAGE_SUFFIX} file, got {str(out)!r}")
    check_writable(out)
    return out
