"""The real robot's data sets rendered in the twin: folders of photos, resumable.

The paper fine-tunes its classifiers on photos of the real board (SPEC, "The real piece-square
set"): 160 photos of one board in the piece-square protocol
(:mod:`twin.core.piece_square_protocol`), and tests them on the game set G, every position of
two replayed games. This module renders both in the twin, as folders of PNG photos that
:class:`twin.perception.photo_set.PhotoSet` reads exactly like a folder of real photos:

* ``piece-square``: ``img_C{c}_R{r}_r{k}.png``, the 63 pieces of ``layout(c, r)`` on their square
  centres, kings and knights turned by ``rotation_deg(piece, k)``;
* ``game``: ``g{game}_p{ply:03d}.png``, the start position and the position after every ply of
  chosen games of a PGN file, with ``positions.json`` (image name -> FEN).

Beside the photos: ``cameras.json`` (image name -> :func:`twin.scenes.render.camera_record` of
the hand camera, plus the true ``board_pose``) and ``manifest.json`` (what made the folder and
the domain it was rendered in).

The parts: the domain every photo is rendered in (:mod:`twin.datagen.real_domain`), the photo
names and the game set's positions (:mod:`twin.datagen.real_names`), the renderer
(:mod:`twin.datagen.real_render`); this module makes and completes the folders.

Rendering is resumable: each PNG is written to a temporary file and renamed
(:func:`twin.files.write_atomic`), so a photo that exists is complete; photos already present
(and of the right size) are skipped.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from twin import config
from twin.core import piece_square_protocol as protocol
from twin.datagen.errors import DatasetDirError, DiskFullError, RealSetError
from twin.datagen.real_domain import REAL_DOMAIN, RECOGNITION_VIEW, RealDomain, domain_gap
from twin.datagen.real_names import game_positions, select_names
from twin.datagen.real_render import RealSetRenderer
from twin.errors import OutputError
from twin.files import is_disk_full, sha256_file, write_atomic, write_json_atomic
from twin.images import encode_png

__all__ = [
    "CAMERAS",
    "MANIFEST",
    "POSITIONS",
    "FORMAT",
    "RenderReport",
    "render_piece_square",
    "render_game_set",
    "png_complete",
]

#: File names beside the photos.
CAMERAS = "cameras.json"
MANIFEST = "manifest.json"
POSITIONS = "positions.json"
#: ``format`` of the manifest of a rendered folder.
FORMAT = "chess-twin-real-set"
FORMAT_VERSION = 1


# ------------------------------------------------------------------------------------------
# Files
# ------------------------------------------------------------------------------------------
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"


def png_complete(path: str | os.PathLike, width: int | None = None,
                 height: int | None = None) -> bool:
    """Whether a file is a whole PNG (signature, header, end chunk) of the given size."""
    try:
        with open(path, "rb") as f:
            head = f.read(24)
            f.seek(0, os.SEEK_END)
            if f.tell() < 45:
                return False
            f.seek(-len(_PNG_END), os.SEEK_END)
            tail = f.read()
    except OSError:
        return False
    if head[:8] != _PNG_SIGNATURE or head[12:16] != b"IHDR" or tail != _PNG_END:
        return False
    w, h = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    return (width is None or w == width) and (height is None or h == height)


@contextmanager
def _writing(path: Path) -> Iterator[None]:
    """Turn the write errors of ``path`` into the set's errors.

    Raises:
        DiskFullError: The disk is full (the files written before are kept).
        twin.errors.OutputError: Another write error.
    """
    try:
        yield
    except OSError as exc:
        if is_disk_full(exc):
            raise DiskFullError(f"the disk is full writing {path}; the photos written so "
                                "far are kept: free space and run the same command again"
                                ) from None
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None


def _write_file(path: Path, blob: bytes) -> None:
    """Write a file atomically (:func:`twin.files.write_atomic`): a file that exists is whole."""
    with _writing(path):
        write_atomic(path, blob)


def _write_json(path: Path, values) -> None:
    with _writing(path):
        write_json_atomic(path, values, indent=1)


# ------------------------------------------------------------------------------------------
# Folders
# ------------------------------------------------------------------------------------------
@dataclass
class RenderReport:
    """What a render run did.

    Attributes:
        folder: The folder.
        kind: ``"piece-square"`` or ``"game"``.
        requested: The photos asked for in this run.
        made: Photos rendered in this run.
        skipped: Photos already present and complete.
        seconds: Wall time of the run (build included).
        render_seconds: Wall time of the photos rendered (pose, render, sensor, PNG, write).
    """

    folder: Path
    kind: str
    requested: int
    made: int
    skipped: int
    seconds: float
    render_seconds: float = 0.0
    names: list[str] = field(default_factory=list)

    @property
    def seconds_per_image(self) -> float:
        """Render time per photo made (0 if none)."""
        return self.render_seconds / self.made if self.made else 0.0


class _Progress:
    """tqdm if installed, else one line per photo on stderr; nothing when disabled."""

    def __init__(self, total: int, initial: int, enabled: bool, desc: str):
        self.bar = None
        self.enabled, self.total, self.count = enabled, total, initial
        if not enabled:
            return
        try:
            from tqdm import tqdm
        except ImportError:
            return
        self.bar = tqdm(total=total, initial=initial, unit="img", desc=desc, file=sys.stderr,
                        dynamic_ncols=True)

    def update(self, name: str) -> None:
        self.count += 1
        if self.bar is not None:
            self.bar.set_postfix_str(name, refresh=False)
            self.bar.update(1)
        elif self.enabled:
            print(f"{self.count}/{self.total} {name}", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _made_by(argv: Sequence[str] | None) -> dict:
    import mujoco

    import twin

    return {"tool": "twin datagen", "twin_version": twin.__version__,
            "mujoco_version": mujoco.__version__, "python": platform.python_version(),
            "machine": platform.node(),
            "command": list(argv) if argv is not None else None,
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds")}


def _identity(kind: str, width: int, height: int, seed: int, domain: RealDomain,
              extra: dict | None = None) -> dict:
    identity = {"kind": kind, "width": width, "height": height, "seed": seed,
                "view": RECOGNITION_VIEW, "domain": domain.to_dict(), **(extra or {})}
    return json.loads(json.dumps(identity))  # as the manifest stores it (tuples -> lists)


def _prepare_folder(out: Path, identity: dict, argv: Sequence[str] | None, names: list[str],
                    domain: RealDomain) -> dict:
    """Create the folder or check that it holds the same set; return the manifest."""
    path = out / MANIFEST
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DatasetDirError(f"cannot create {out}: {exc.strerror or exc}") from None
    if not out.is_dir():
        raise DatasetDirError(f"{out} is not a folder")
    if path.exists():
        try:
            manifest = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise DatasetDirError(f"cannot read {path}: {exc}") from None
        if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
            raise DatasetDirError(f"{out} holds another kind of data set ({MANIFEST} is not a "
                                  f"{FORMAT} manifest)")
        old = manifest.get("identity", {})
        for key, value in identity.items():
            if old.get(key) != value:
                raise DatasetDirError(
                    f"{out} holds a {old.get('kind')} set made with other settings ({key}: "
                    f"{_short(old.get(key))} there, {_short(value)} now): choose another --out")
        return manifest
    strays = [n for n in names if (out / n).exists()]
    if strays:
        raise DatasetDirError(f"{out} holds {strays[0]} but no {MANIFEST}: not a folder this "
                              "command made; choose another --out")
    manifest = {"format": FORMAT, "format_version": FORMAT_VERSION, "kind": identity["kind"],
                "identity": identity, "outside_training_ranges": domain_gap(domain),
                "made_by": _made_by(argv), "runs": []}
    _write_json(path, manifest)
    return manifest


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _render_folder(out: Path, kind: str, names: list[str], fens: dict[str, str] | None,
                   width: int, height: int, seed: int, domain: RealDomain,
                   progress: bool, manifest: dict, on_image: Callable[[str], None] | None,
                   all_names: list[str]) -> RenderReport:
    t0 = time.perf_counter()
    todo = [n for n in names if not png_complete(out / n, width, height)]
    report = RenderReport(out, kind, len(names), 0, len(names) - len(todo), 0.0)
    record = None
    bar = _Progress(len(names), len(names) - len(todo), progress and bool(todo), kind)
    renderer = RealSetRenderer(kind, width, height, seed, domain) if todo else None
    try:
        if renderer is not None:
            record = renderer.camera_record()
        for name in todo:
            t = time.perf_counter()
            bgr = renderer.photo(name, None if fens is None else fens[name])
            _write_file(out / name, encode_png(bgr))
            report.render_seconds += time.perf_counter() - t
            report.made += 1
            report.names.append(name)
            _write_cameras(out, record, all_names, width, height)
            bar.update(name)
            if on_image is not None:
                on_image(name)
    finally:
        bar.close()
        if renderer is not None:
            renderer.close()
    if record is None and not (out / CAMERAS).exists() and report.skipped:
        with RealSetRenderer(kind, width, height, seed, domain) as r:
            record = r.camera_record()
    if record is not None:
        _write_cameras(out, record, all_names, width, height)
    report.seconds = time.perf_counter() - t0
    manifest.setdefault("runs", []).append({
        "requested": report.requested, "made": report.made, "skipped": report.skipped,
        "seconds": round(report.seconds, 2), "render_seconds": round(report.render_seconds, 2),
        "finished": datetime.now(timezone.utc).isoformat(timespec="seconds")})
    manifest["present"] = sum(png_complete(out / n, width, height) for n in all_names)
    manifest["total"] = len(all_names)
    manifest["complete"] = manifest["present"] == len(all_names)
    _write_json(out / MANIFEST, manifest)
    return report


def _write_cameras(out: Path, record: dict | None, all_names: list[str], width: int,
                   height: int) -> None:
    """Write ``cameras.json``: the camera record of every complete photo of the folder.

    The camera is fixed for a set, so every photo's record is the same one.
    """
    if record is None:
        return
    present = [n for n in all_names if png_complete(out / n, width, height)]
    _write_json(out / CAMERAS, {n: record for n in present})


def render_piece_square(out: str | os.PathLike, *, width: int = config.CAMERA_WIDTH,
                        height: int = config.CAMERA_HEIGHT, seed: int = 0,
                        images: str | Sequence[str] | None = None, progress: bool = True,
                        domain: RealDomain = REAL_DOMAIN, argv: Sequence[str] | None = None,
                        on_image: Callable[[str], None] | None = None) -> RenderReport:
    """Render the piece-square set (or some of its photos) into a folder; resumable.

    Args:
        out: The folder (created; a folder this function made before is completed).
        width, height: Image size (px; default the ZED2's HD1080).
        seed: Seed of the sensor noise.
        images: Names and glob patterns to render (:func:`select_names`); default all 160.
        progress: Show a progress bar.
        domain: The look (default :data:`REAL_DOMAIN`).
        argv: The command line, recorded in the manifest.
        on_image: Called with each photo's name after it is written.

    Raises:
        RealSetError: Bad size or image names.
        twin.datagen.errors.DatasetDirError: A folder holding something else or a set made with
            other settings.
    """
    _check_size(width, height)
    all_names = protocol.all_image_names()
    names = select_names(all_names, images)
    folder = Path(out)
    manifest = _prepare_folder(folder, _identity("piece-square", width, height, seed, domain),
                               argv, all_names, domain)
    return _render_folder(folder, "piece-square", names, None, width, height, seed, domain,
                          progress, manifest, on_image, all_names)


def render_game_set(out: str | os.PathLike, pgn: str | os.PathLike, games: Sequence[int], *,
                    width: int = config.CAMERA_WIDTH, height: int = config.CAMERA_HEIGHT,
                    seed: int = 0, images: str | Sequence[str] | None = None,
                    progress: bool = True, domain: RealDomain = REAL_DOMAIN,
                    argv: Sequence[str] | None = None,
                    on_image: Callable[[str], None] | None = None) -> RenderReport:
    """Render the game set G of chosen games of a PGN file into a folder; resumable.

    Writes ``positions.json`` (image name -> FEN of every position of the games) first, then the
    photos ``g{game}_p{ply:03d}.png``.

    Raises:
        twin.core.pgn.PgnError: See :func:`game_positions`.
        RealSetError, twin.datagen.errors.DatasetDirError: See :func:`render_piece_square`.
    """
    _check_size(width, height)
    path = Path(pgn).expanduser()
    positions = game_positions(path, games)
    all_names = list(positions)
    names = select_names(all_names, images)
    folder = Path(out)
    extra = {"pgn": str(path.resolve()), "pgn_sha256": sha256_file(path),
             "games": [int(g) for g in dict.fromkeys(games)]}
    manifest = _prepare_folder(folder, _identity("game", width, height, seed, domain, extra),
                               argv, all_names, domain)
    _write_json(folder / POSITIONS, positions)
    return _render_folder(folder, "game", names, positions, width, height, seed, domain,
                          progress, manifest, on_image, all_names)


def _check_size(width: int, height: int) -> None:
    if width < 64 or height < 36:
        raise RealSetError(f"image size {width}x{height} is too small (at least 64x36)")
    from twin.scenes.render import check_image_size

    check_image_size(width, height)
