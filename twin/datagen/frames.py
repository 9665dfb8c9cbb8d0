"""One RGB render and one segmentation render per image, into reused buffers.

A lean counterpart of :class:`twin.scenes.render.SceneRenderer` for the generator's hot loop:
one GL context of the image size per process, the scene updated once per image through the same
:class:`twin.scenes.culling.Culler` (what the view cannot show or shadow is left out: the room
below the table top and most of the arm), no skybox and no mirror reflections (invisible behind
the table and the wall, and each costs a full pass with Mesa's llvmpipe), multisampling and the
shadow map size set when the context is made, and the segmentation decoded straight into a
per-image label map through a lookup table.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import mujoco
import numpy as np

from twin.scenes.builder import UNDER_TABLE_GROUP
from twin.scenes.culling import Culler, update_without

#: Label of a segmentation pixel that shows something that can hide a piece (robot, distractor).
OCCLUDER = 255


@dataclass(frozen=True)
class RenderSettings:
    """How the generator renders.

    Attributes:
        width: Image width (px).
        height: Image height (px).
        shadow_size: Side of the shadow map (px).
        samples: Multisampling (0: none; the sensor blur anti-aliases).
        cull: Leave out what the view cannot show (:mod:`twin.scenes.culling`; the image is
            the same). False draws everything, for comparisons.
    """

    width: int
    height: int
    shadow_size: int = 1024
    samples: int = 0
    cull: bool = True


class FrameRenderer:
    """Renders a fixed camera of a model at one size, in RGB and as a segmentation.

    Args:
        model: The compiled model (its off-screen buffer must hold the size).
        settings: Size and quality.
    """

    def __init__(self, model: mujoco.MjModel, settings: RenderSettings):
        off = model.vis.global_
        if settings.width > off.offwidth or settings.height > off.offheight:
            raise ValueError(f"{settings.width}x{settings.height} exceeds the scene's off-screen "
                             f"buffer {off.offwidth}x{off.offheight}")
        self.model = model
        self.settings = settings
        model.vis.quality.shadowsize = settings.shadow_size
        model.vis.quality.offsamples = settings.samples
        w, h = settings.width, settings.height
        self._gl = mujoco.GLContext(w, h)
        self._gl.make_current()
        self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_50)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._con.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._rect = mujoco.MjrRect(0, 0, w, h)
        self._scn = mujoco.MjvScene(model, maxgeom=4000)
        self._seg_scn = mujoco.MjvScene(model, maxgeom=4000)
        self._opt = mujoco.MjvOption()
        self._seg_opt = mujoco.MjvOption()
        self._data: mujoco.MjData | None = None
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._rgb = np.empty((h, w, 3), np.uint8)
        self._seg = np.empty((h, w, 3), np.uint8)
        self._depth = np.empty((h, w), np.float32)
        self._culler: Culler | None = None

    def upload_meshes(self, meshes: list[int]) -> None:
        """Upload meshes whose vertices changed since the context was made."""
        if meshes:
            self._gl.make_current()
        for mesh in meshes:
            mujoco.mjr_uploadMesh(self.model, self._con, mesh)

    def update(self, data: mujoco.MjData, camera: str) -> None:
        """Take the scene from ``data`` as seen by a named camera (once per image)."""
        self._cam.fixedcamid = self.model.camera(camera).id
        self._data = data
        if self._culler is None or self._culler.data is not data:
            self._culler = Culler(self.model, data, enabled=self.settings.cull)

        def update(option: mujoco.MjvOption) -> mujoco.MjvScene:
            mujoco.mjv_updateScene(self.model, data, option, None, self._cam,
                                   mujoco.mjtCatBit.mjCAT_ALL, self._scn)
            return self._scn

        self._culler.update(update, self._opt, self.settings.width, self.settings.height)
        self._scn.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = 0
        self._scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0

    @property
    def last_unseen(self) -> int:
        """How many geoms beside the room the last update left out (0 before any)."""
        return 0 if self._culler is None else self._culler.last_unseen

    def bgr(self, depth: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
        """Render the colour image as (H, W, 3) BGR (OpenCV's order) and, if asked, the depth.

        Returns:
            The image, top row first, and the depth (H, W) in metres along the optical axis
            (or None).
        """
        self._gl.make_current()
        mujoco.mjr_render(self._rect, self._scn, self._con)
        mujoco.mjr_readPixels(self._rgb, self._depth if depth else None, self._rect, self._con)
        bgr = cv2.cvtColor(cv2.flip(self._rgb, 0), cv2.COLOR_RGB2BGR)
        return bgr, (cv2.flip(self._linear_depth(), 0) if depth else None)

    def _linear_depth(self) -> np.ndarray:
        extent = self.model.stat.extent
        near = np.float32(self.model.vis.map.znear * extent)
        far = np.float32(self.model.vis.map.zfar * extent)
        return near * far / ((far - near) * self._depth + near)  # depth map: 0 at far

    def labels(self, geom_labels: np.ndarray, below: list[int] = ()) -> np.ndarray:
        """Render the segmentation and map each pixel to a label (H, W) uint8.

        Args:
            geom_labels: Label (uint8) of each model geom; pixels of no geom (background) get 0.
            below: Geoms of label 0 that hide nothing labelled (e.g. the table and the board
                under the pieces, :func:`twin.scenes.culling.flat_geoms_below`): left out of the
                segmentation, whose fill they would dominate. What the view cannot show (the
                room below the table top, the geoms outside the view: the arm links kept in
                the colour image only for their shadows) is left out too.
        """
        self._gl.make_current()
        culled = [] if self._culler is None else self._culler.outside  # no shadows here
        leave_out = sorted(set(culled) | set(below))
        room = self._culler is not None and self._culler.last_occlusion.under_table
        self._seg_opt.geomgroup[UNDER_TABLE_GROUP] = 0 if room else 1

        def update(option: mujoco.MjvOption) -> mujoco.MjvScene:
            mujoco.mjv_updateScene(self.model, self._data, option, None, self._cam,
                                   mujoco.mjtCatBit.mjCAT_ALL, self._seg_scn)
            return self._seg_scn

        scn = update_without(self.model, leave_out, update, self._seg_opt)
        scn.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 1
        scn.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 1
        scn.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = 0
        scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        mujoco.mjr_render(self._rect, scn, self._con)
        mujoco.mjr_readPixels(self._seg, None, self._rect, self._con)
        n = scn.ngeom
        lut = np.zeros(max(n + 1, 256), np.uint8)
        for i in range(n):
            g = scn.geoms[i]
            if g.segid >= 0 and g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.objid >= 0:
                lut[g.segid + 1] = geom_labels[g.objid]
        if n + 1 < 256:  # ids fit the red channel: one table lookup
            out = cv2.LUT(np.ascontiguousarray(self._seg[..., 0]), lut[:256])
        else:
            index = self._seg[..., 0].astype(np.int32) | (self._seg[..., 1].astype(np.int32) << 8)
            out = lut[np.minimum(index, n)]
        return cv2.flip(out, 0)

    def close(self) -> None:
        """Free the GL context."""
        if self._gl is not None:
            self._gl.make_current()
            self._con.free()
            self._gl.free()
            self._gl = None

    def __enter__(self) -> "FrameRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
