"""Check a planned arm motion for collisions with the world, kinematically, in MuJoCo.

:class:`CollisionChecker` keeps a scratch copy of the scene's data. For each configuration of a
planned joint path it puts the arm (and the fingers' opening) there, moves a held piece along
with the hand (keeping its pose relative to the TCP), runs MuJoCo's collision detection and
collects the contacts that penetrate: hand, arm or held piece against the board, the table, the
capture box or any other piece. Expected contacts are ignored: the fingers on the held piece,
the held piece on the board where it is set down or picked up, and the Panda's own links.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from twin.scenes.builder import PANDA_PREFIX, TwinScene, piece_body_name

#: Where a piece taken out of the scene is put for a check (far below the floor).
_AWAY = np.array([5.0, 5.0, -5.0])
#: Contacts shallower than this (m) are not reported.
PENETRATION_TOLERANCE = 5e-4


@dataclass(frozen=True)
class Collision:
    """A penetrating contact found along a planned path.

    Attributes:
        segment: Label of the path segment (``descend``, ``transit``, ...).
        fraction: Where along the segment (0 at its start, 1 at its end).
        geom1: One geom's name (the robot's or the held piece's).
        geom2: The other geom's name.
        depth: Penetration depth (m).
    """

    segment: str
    fraction: float
    geom1: str
    geom2: str
    depth: float

    def to_dict(self) -> dict:
        """Return a JSON-ready dict."""
        return {"segment": self.segment, "fraction": round(self.fraction, 3), "geom1": self.geom1,
                "geom2": self.geom2, "depth_mm": round(self.depth * 1000, 2)}


class CollisionChecker:
    """Kinematic collision checks of arm paths in a scene (see the module docstring).

    Args:
        scene: The (prepared) scene; its current state is copied at each check.
        arm_qpos: qpos addresses of the 7 arm joints.
        finger_qpos: qpos addresses of the two finger joints.
    """

    def __init__(self, scene: TwinScene, arm_qpos: np.ndarray, finger_qpos: np.ndarray) -> None:
        self.scene = scene
        self.model = scene.model
        self.scratch = mujoco.MjData(self.model)
        self.arm_qpos = arm_qpos
        self.finger_qpos = finger_qpos
        m = self.model
        self.robot_body = np.array([m.body(b).name.startswith(PANDA_PREFIX)
                                    for b in range(m.nbody)])
        self.tcp_site = m.site(PANDA_PREFIX + "tcp").id
        self.board_geoms = {m.geom("board").id, m.geom("table").id}

    def check(
        self,
        segment: str,
        arm_path: np.ndarray,
        finger_opening: float,
        held_piece: str | None = None,
        ignore_pieces: tuple[str, ...] = (),
        stride: int = 1,
        held_offset: np.ndarray | None = None,
        overrides: dict[str, np.ndarray | None] | None = None,
    ) -> list[Collision]:
        """Return the penetrating contacts along a joint path, the deepest per geom pair.

        Args:
            segment: Label for the report.
            arm_path: Arm configurations, shape (N, 7), in order.
            finger_opening: Finger joint position (m) along the path.
            held_piece: Placement name of a piece the fingers hold (moves with the hand).
            ignore_pieces: Pieces whose contacts with the fingers are expected (being grasped or
                just released).
            stride: Check every ``stride``-th configuration (and always the last).
            held_offset: World offset of the held piece's origin from the TCP (planning: the
                piece hangs there); default: its pose relative to the TCP now (execution).
            overrides: Pieces to put elsewhere first (planning a later step of a move): name ->
                world position of its origin, or None to take it out of the scene.
        """
        m, d = self.model, self.scratch
        d.qpos[:] = self.scene.data.qpos
        d.qvel[:] = 0.0
        for name, position in (overrides or {}).items():
            adr = m.jnt_qposadr[m.body_jntadr[m.body(piece_body_name(name)).id]]
            d.qpos[adr:adr + 3] = _AWAY if position is None else position
        mujoco.mj_kinematics(m, d)
        held_body = m.body(piece_body_name(held_piece)).id if held_piece else -1
        held_adr = m.jnt_qposadr[m.body_jntadr[held_body]] if held_piece else -1
        relative = None
        if held_piece and held_offset is None:
            relative = _relative_pose(d, self.tcp_site, held_body)
        ignored = {m.body(piece_body_name(n)).id for n in ignore_pieces}
        deepest: dict[tuple[str, str], Collision] = {}
        indices = list(range(0, len(arm_path), max(stride, 1)))
        if indices[-1] != len(arm_path) - 1:
            indices.append(len(arm_path) - 1)
        for k in indices:
            d.qpos[self.arm_qpos] = arm_path[k]
            d.qpos[self.finger_qpos] = finger_opening
            if relative is not None:
                mujoco.mj_kinematics(m, d)
                pos, quat = _apply_relative(d, self.tcp_site, relative)
                d.qpos[held_adr:held_adr + 3] = pos
                d.qpos[held_adr + 3:held_adr + 7] = quat
            elif held_piece:
                mujoco.mj_kinematics(m, d)
                d.qpos[held_adr:held_adr + 3] = d.site_xpos[self.tcp_site] + held_offset
            mujoco.mj_kinematics(m, d)  # poses only: the contacts need nothing else
            mujoco.mj_collision(m, d)
            fraction = k / max(len(arm_path) - 1, 1)
            if d.ncon == 0:
                continue
            contacts = d.contact
            deep = np.flatnonzero(contacts.dist[: d.ncon] <= -PENETRATION_TOLERANCE)
            for index in deep:
                c = contacts[int(index)]
                b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
                r1, r2 = self.robot_body[b1], self.robot_body[b2]
                h1, h2 = b1 == held_body, b2 == held_body
                if not (r1 or r2 or h1 or h2) or (r1 and r2):
                    continue
                if (r1 and (h2 or b2 in ignored)) or (r2 and (h1 or b1 in ignored)):
                    continue
                if (h1 and c.geom2 in self.board_geoms) or (h2 and c.geom1 in self.board_geoms):
                    continue
                first, second = (c.geom1, c.geom2) if (r1 or h1) else (c.geom2, c.geom1)
                key = (m.geom(first).name, m.geom(second).name)
                depth = float(-c.dist)
                if key not in deepest or depth > deepest[key].depth:
                    deepest[key] = Collision(segment, fraction, key[0], key[1], depth)
        return list(deepest.values())


def _relative_pose(d: mujoco.MjData, site: int, body: int) -> tuple[np.ndarray, np.ndarray]:
    r_site = d.site_xmat[site].reshape(3, 3)
    r_body = d.xmat[body].reshape(3, 3)
    return r_site.T @ (d.xpos[body] - d.site_xpos[site]), r_site.T @ r_body


def _apply_relative(d: mujoco.MjData, site: int,
                    relative: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    r_site = d.site_xmat[site].reshape(3, 3)
    pos = d.site_xpos[site] + r_site @ relative[0]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, (r_site @ relative[1]).ravel())
    return pos, quat
