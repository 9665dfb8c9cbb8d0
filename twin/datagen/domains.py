"""The data generator's domains: named presets of its randomization ranges (``--domain``).

* ``robot`` (the default): what the robot's own hand camera sees of its own board and set, in
  a lab: :class:`~twin.datagen.randomize.Ranges` as it stands.
* ``wide``: what people's photos of other boards and sets show, for recognition that also reads
  real photos. Beyond ``robot``: half the images are a person's photo
  (:mod:`twin.datagen.photo_camera`: any side and corner, 20 deg above the table to straight
  down, 0.45-1.0 m, a phone's 60-75 deg lens, the arm hidden); other board prints
  (:data:`twin.datagen.props.BOARD_LOOKS`: green and brown vinyl with coordinates and no
  markers, dark wood without either, grey with markers) and glossier boards; club plastic in
  cream and glossy black and ebonised wood beside the robot's sets; home and office light
  (2,500-7,000 K, dimmer and brighter); a phone's processing (sharpening, downscaling to 0.35-1,
  JPEG 35-95, stronger white-balance and exposure errors); in 60 % of the images the
  position's captured pieces stand beside the board (:mod:`twin.datagen.captured`); piece sets
  of other proportions, 0.9-1.1 the robot set's width and 0.88-1.12 its height, each type's
  height a further +-4 % (:mod:`twin.datagen.piece_stretch`); in 40 % of the images a board that
  folds (any but solid wood) shows the creases of folding in half or in quarters
  (:mod:`twin.datagen.folds`); in a person's photo the board has squares of 45-60 mm (the
  whole print, the pieces and the captured ones' rows scale with it; the robot's own views keep
  its 50 mm board).

Every range of a preset is recorded in the data set's manifest (its config's ``ranges``) and in
each image's parameters (``params``: ``domain``, the camera's ``photo`` pose, the board's
``look``, the sensor's ``sharpen`` and ``downscale``, the ``captured`` pieces and where they
stand, the ``piece_scale`` of each type, the ``folds``, the ``square_size``). What the wide
domain does not yet vary: a fold's bend (its crease is drawn; the board stays flat), and the
square size of the boards the robot's own camera sees (always its 50 mm board).
"""

from __future__ import annotations

from dataclasses import replace

from twin.datagen.errors import UnknownDomainError
from twin.datagen.randomize import Ranges

#: The presets, by name.
DOMAINS = ("robot", "wide")


def domain_ranges(name: str) -> Ranges:
    """Return the ranges of a preset (see the module).

    Raises:
        UnknownDomainError: For a name not in :data:`DOMAINS`.
    """
    if name == "robot":
        return Ranges()
    if name == "wide":
        return replace(
            Ranges(), domain="wide", photo_share=0.5,
            board_looks=("printed", "vinyl_green", "vinyl_brown", "wood_dark", "grey_markers"),
            board_specular=(0.05, 0.6), board_shininess=(0.1, 0.9), wide_piece_sets=True,
            kelvin=(2500.0, 7000.0), key_intensity=(0.30, 0.95), ambient=(0.05, 0.32),
            exposure_stops=(-0.8, 0.6), white_balance=0.10, sharpen=(0.0, 1.2),
            downscale=(0.35, 1.0), jpeg_quality=(35, 95), captured_share=0.6,
            piece_width_scale=(0.9, 1.1), piece_height_scale=(0.88, 1.12), fold_share=0.4,
            square_size=(0.045, 0.060))
    raise UnknownDomainError(f"unknown domain {name!r}: choose one of {', '.join(DOMAINS)}")
