"""Rendering throughput: the full scene's ready view against a near-empty scene (the floor).

Measures images per second (scene update, render, read-back to a numpy array) for the ready view
of the start position and for a near-empty MuJoCo scene (a plane, a box and a light: the least
any image costs on this machine and GL back end), at 1920x1080 and 640x360, and writes
``benchmarks/results/render.json``. The floor is measured twice: at MuJoCo's default render
quality, and at the scene's own (multisampling, shadow map size). Target: the full scene at 1080p within 3x of the floor's
time per image.

Usage: ``python benchmarks/render.py [--frames N] [--out PATH]``
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import platform
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

SIZES = ((1920, 1080), (640, 360))


def floor_model(width: int, height: int, quality: mujoco.MjModel | None = None) -> mujoco.MjModel:
    """A near-empty scene: a plane, a box, a light and a camera.

    Args:
        width: Off-screen width.
        height: Off-screen height.
        quality: A model whose render quality (multisampling, shadow map size) the floor takes;
            default MuJoCo's own defaults.
    """
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth, spec.visual.global_.offheight = width, height
    if quality is not None:
        spec.visual.quality.offsamples = int(quality.vis.quality.offsamples)
        spec.visual.quality.shadowsize = int(quality.vis.quality.shadowsize)
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2, 2, 0.1])
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.1], pos=[0, 0, 0.1])
    spec.worldbody.add_light(pos=[0, 0, 2], dir=[0, 0, -1])
    spec.worldbody.add_camera(name="cam", pos=[0, -1.0, 0.6], xyaxes=[1, 0, 0, 0, 0.5, 1])
    return spec.compile()


def gl_renderer_string() -> str | None:
    """Return GL_RENDERER of the current context, if the GL library can be reached."""
    for name in ("libOpenGL.so.0", "libGL.so.1"):
        try:
            lib = ctypes.CDLL(name)
        except OSError:
            continue
        lib.glGetString.restype = ctypes.c_char_p
        value = lib.glGetString(0x1F01)  # GL_RENDERER
        if value:
            return value.decode()
    return None


def time_frames(renderer: mujoco.Renderer, data: mujoco.MjData, camera: str, frames: int) -> float:
    """Return the mean seconds per image after two warm-up frames."""
    for _ in range(2):
        renderer.update_scene(data, camera=camera)
        renderer.render()
    start = time.perf_counter()
    for _ in range(frames):
        renderer.update_scene(data, camera=camera)
        renderer.render()
    return (time.perf_counter() - start) / frames


def _floor_seconds(model: mujoco.MjModel, width: int, height: int, frames: int) -> float:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with mujoco.Renderer(model, height, width) as renderer:
        return time_frames(renderer, data, "cam", frames)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "render.json"))
    args = parser.parse_args()

    from twin.scenes.builder import build_scene
    from twin.scenes.render import SceneRenderer, camera_name

    t0 = time.perf_counter()
    scene = build_scene()
    build_s = time.perf_counter() - t0
    results: dict = {"frames": args.frames, "scene_build_s": round(build_s, 3), "sizes": {}}
    gl = None
    for width, height in SIZES:
        full = SceneRenderer(scene)._renderer(width, height)
        full_s = time_frames(full, scene.data, camera_name(scene, "ready"), args.frames)
        gl = gl or gl_renderer_string()
        floor_s, matched_s = (
            _floor_seconds(floor_model(width, height, quality), width, height, args.frames)
            for quality in (None, scene.model)
        )
        full.close()
        key = f"{width}x{height}"
        results["sizes"][key] = {
            "full_scene_images_per_s": round(1 / full_s, 2),
            "full_scene_s_per_image": round(full_s, 4),
            "floor_images_per_s": round(1 / floor_s, 2),
            "floor_s_per_image": round(floor_s, 4),
            "ratio_full_to_floor": round(full_s / floor_s, 2),
            "floor_at_scene_quality_s_per_image": round(matched_s, 4),
            "ratio_full_to_floor_at_scene_quality": round(full_s / matched_s, 2),
        }
        print(f"{key}: full scene {1 / full_s:6.2f} img/s ({full_s * 1000:6.1f} ms), "
              f"floor {1 / floor_s:6.2f} img/s ({floor_s * 1000:6.1f} ms), "
              f"ratio {full_s / floor_s:.2f}; floor at the scene's quality "
              f"({matched_s * 1000:.1f} ms): ratio {full_s / matched_s:.2f}")
    ratio = results["sizes"]["1920x1080"]["ratio_full_to_floor"]
    results["target"] = {"ratio_full_to_floor_1080p_max": 3.0, "met": ratio <= 3.0}
    results["scene_quality"] = {
        "offsamples": int(scene.model.vis.quality.offsamples),
        "shadowsize": int(scene.model.vis.quality.shadowsize),
    }
    results["machine"] = {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "load_average_1m": round(os.getloadavg()[0], 2),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "MUJOCO_GL": os.environ.get("MUJOCO_GL"),
        "gl_renderer": gl,
    }
    print(f"1080p ratio {ratio} (target <= 3): {'met' if ratio <= 3 else 'NOT met'}; "
          f"renderer {gl}; load {results['machine']['load_average_1m']}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
