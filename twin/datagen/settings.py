"""The settings of a data set: everything that decides its images, recorded in its manifest."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

import numpy as np

from twin import config
from twin.datagen.randomize import Ranges

#: Name and version of the data set format (manifest and shards).
FORMAT = "chess-twin-datagen"
FORMAT_VERSION = 1


@dataclass(frozen=True)
class GenerationConfig:
    """What a data set is made with; two runs with equal configs make equal data sets.

    Attributes:
        positions: Number of positions (one image each).
        seed: The data set's seed (positions, splits and every image's parameters).
        width: Image width (px).
        height: Image height (px).
        pgn: The PGN file the positions come from (None: seeded self-play).
        pgn_sha256: Its checksum (checked on resume).
        shard_size: Images per shard.
        image_format: ``"jpeg"`` (at each image's drawn quality) or ``"png"``.
        depth: Whether to store a depth map per image.
        shadow_size: Shadow map side (px).
        samples: Multisampling of the renders (0: none).
        ranges: The randomization ranges.
    """

    positions: int
    seed: int = 0
    width: int = config.CAMERA_WIDTH
    height: int = config.CAMERA_HEIGHT
    pgn: str | None = None
    pgn_sha256: str | None = None
    shard_size: int = 100
    image_format: str = "jpeg"
    depth: bool = False
    shadow_size: int = 1024
    samples: int = 0
    ranges: Ranges = field(default_factory=Ranges)

    def to_dict(self) -> dict:
        """Return the config as JSON-ready values."""
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict) -> "GenerationConfig":
        """Rebuild a config from :meth:`to_dict` (unknown keys are an error)."""
        values = dict(values)
        ranges = values.pop("ranges", {})
        range_values = {f.name: tuple(ranges[f.name]) if isinstance(ranges.get(f.name), list)
                        else ranges[f.name] for f in fields(Ranges) if f.name in ranges}
        return cls(**values, ranges=Ranges(**range_values))

    def shard_ranges(self) -> list[tuple[int, int]]:
        """Return the (start, stop) sample indices of every shard."""
        return [(start, min(start + self.shard_size, self.positions))
                for start in range(0, self.positions, self.shard_size)]


def sample_seed(seed: int, index: int) -> int:
    """Return the seed of image ``index`` of a data set (a 63-bit integer)."""
    state = np.random.SeedSequence([seed, index]).generate_state(2, np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1]))
