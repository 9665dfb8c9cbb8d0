"""A person's photo of the board: a free camera from any side, any elevation, a phone's lens.

The robot's hand camera stands on White's side, at the robot's views. Photos people take of a
board (the real photos recognition must also read) come from any side and corner, from low
(20 deg above the table) to straight down, at arm's length, through a phone's wide lens.
:func:`photo_pose` draws such a camera: the aim a little off the board's centre, an azimuth all
round it, an elevation, a distance and a field of view, and returns the camera's pose as MuJoCo
wants it for a world camera (position, the (w, x, y, z) quaternion of a camera looking along its
-z with +y up) and its vertical field of view.
"""

from __future__ import annotations

import math

import numpy as np

from twin.core.transforms import Rotation, look_at_mujoco


def photo_pose(rng: np.random.Generator, centre: np.ndarray, *,
               elevation_deg: tuple[float, float], distance: tuple[float, float],
               hfov_deg: tuple[float, float], aim: float, roll_deg: float,
               aspect: float) -> dict:
    """Draw one photo camera looking at the board (see the module).

    Args:
        rng: The image's generator.
        centre: World (3,) centre of the board's top.
        elevation_deg: Range of the camera's elevation above the table, seen from the aim.
        distance: Range of its distance from the aim (m).
        hfov_deg: Range of the horizontal field of view (a phone's main camera: 60-75 deg).
        aim: Largest offset of the aim from the board's centre per axis (m).
        roll_deg: Largest roll of the camera about its axis (deg).
        aspect: Image width over height.

    Returns:
        ``azimuth_deg`` (from +x towards +y, around the aim), ``elevation_deg``, ``distance``,
        ``hfov_deg``, ``fovy_deg``, ``roll_deg``, ``pos`` (3,) and ``quat`` (w, x, y, z).
    """
    target = np.asarray(centre, dtype=float) + np.array(
        [rng.uniform(-aim, aim), rng.uniform(-aim, aim), 0.0])
    azimuth = rng.uniform(0.0, 360.0)
    elevation = rng.uniform(*elevation_deg)
    d = rng.uniform(*distance)
    hfov = rng.uniform(*hfov_deg)
    roll = rng.uniform(-roll_deg, roll_deg)
    az, el = math.radians(azimuth), math.radians(min(elevation, 89.5))  # 90: up is undefined
    pos = target + d * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                                 math.sin(el)])
    R = look_at_mujoco(pos, target) @ Rotation.from_euler("z", roll, degrees=True).as_matrix()
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    fovy = math.degrees(2 * math.atan(math.tan(math.radians(hfov) / 2) / aspect))
    return {"azimuth_deg": azimuth, "elevation_deg": elevation, "distance": d,
            "hfov_deg": hfov, "fovy_deg": fovy, "roll_deg": roll,
            "pos": pos.tolist(), "quat": [w, x, y, z]}
