"""Rendering throughput: the full scene's ready view against a near-empty scene (the floor).

Measures images per second (scene update, render, read-back to a numpy array) for the ready view
of the start position and for a near-empty MuJoCo scene (a plane, a box and a light: the least
any image costs on this machine and GL back end), at 1920x1080 and 640x360, and writes
``benchmarks/results/render.json``. The full scene is rendered the way the project renders it,
through :class:`twin.scenes.render.SceneRenderer` (which leaves out what the view provably cannot
show, see that module); it is also measured with that culling off (``cull=False``, everything
drawn as MuJoCo does) for comparison. The floor is measured twice: at MuJoCo's default render
quality, and at the scene's own (multisampling, shadow map size). Target: the full scene at 1080p
within 3x of the floor's time per image.

The machine may be shared: every measurement is split into rounds, and the rounds of the scene
and of the floor alternate, so that each sees the same load; the load averages before and after
are recorded. Each figure is the mean over all its frames; the ratio of the per-round medians is
given too.

Usage: ``python benchmarks/render.py [--frames N] [--rounds R] [--out PATH]``
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import platform
import statistics
import time
from collections.abc import Callable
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


def time_frames(renderer: mujoco.Renderer, update: Callable[[], object], frames: int) -> float:
    """Return the mean seconds per image (update, render, read-back) over ``frames`` images."""
    start = time.perf_counter()
    for _ in range(frames):
        update()
        renderer.render()
    return (time.perf_counter() - start) / frames


def _warm(renderer: mujoco.Renderer, update: Callable[[], object]) -> None:
    for _ in range(2):
        update()
        renderer.render()


def _floor_case(width: int, height: int, quality: mujoco.MjModel | None):
    model = floor_model(width, height, quality)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    renderer = mujoco.Renderer(model, height, width)
    return renderer, lambda: renderer.update_scene(data, camera="cam")


def _scene_case(scene, width: int, height: int, cull: bool):
    from twin.scenes.render import SceneRenderer

    scene_renderer = SceneRenderer(scene, cull=cull)
    renderer = scene_renderer.update("ready", width, height)
    return scene_renderer, renderer, lambda: scene_renderer.update("ready", width, height)


def _load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20, help="images per measurement")
    parser.add_argument("--rounds", type=int, default=5,
                        help="rounds each measurement is split into, alternating with the others")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "render.json"))
    args = parser.parse_args()
    rounds = max(1, min(args.rounds, args.frames))
    per_round = max(1, args.frames // rounds)

    from twin.scenes.builder import build_scene

    t0 = time.perf_counter()
    scene = build_scene()
    build_s = time.perf_counter() - t0
    results: dict = {"frames": per_round * rounds, "rounds": rounds, "scene_build_s": round(build_s, 3),
                     "load_average_before": _load(), "sizes": {}}
    gl = None
    occlusion = None
    for width, height in SIZES:
        full_sr, full, full_update = _scene_case(scene, width, height, cull=True)
        occlusion = full_sr.last_occlusion
        gl = gl or gl_renderer_string()
        plain_sr, plain, plain_update = _scene_case(scene, width, height, cull=False)
        floor, floor_update = _floor_case(width, height, None)
        matched, matched_update = _floor_case(width, height, scene.model)
        cases = {"full": (full, full_update), "full_no_culling": (plain, plain_update),
                 "floor": (floor, floor_update), "floor_at_scene_quality": (matched, matched_update)}
        times: dict[str, list[float]] = {name: [] for name in cases}
        for renderer, update in cases.values():
            _warm(renderer, update)
        for _ in range(rounds):
            for name, (renderer, update) in cases.items():
                times[name].append(time_frames(renderer, update, per_round))
        full_sr.close()
        plain_sr.close()
        floor.close()
        matched.close()
        mean = {name: sum(t) / len(t) for name, t in times.items()}
        median = {name: statistics.median(t) for name, t in times.items()}
        full_s, floor_s = mean["full"], mean["floor"]
        matched_s, plain_s = mean["floor_at_scene_quality"], mean["full_no_culling"]
        key = f"{width}x{height}"
        results["sizes"][key] = {
            "full_scene_images_per_s": round(1 / full_s, 2),
            "full_scene_s_per_image": round(full_s, 4),
            "floor_images_per_s": round(1 / floor_s, 2),
            "floor_s_per_image": round(floor_s, 4),
            "ratio_full_to_floor": round(full_s / floor_s, 2),
            "ratio_full_to_floor_of_round_medians": round(median["full"] / median["floor"], 2),
            "floor_at_scene_quality_s_per_image": round(matched_s, 4),
            "ratio_full_to_floor_at_scene_quality": round(full_s / matched_s, 2),
            "full_scene_no_culling_s_per_image": round(plain_s, 4),
            "ratio_full_no_culling_to_floor": round(plain_s / floor_s, 2),
            "round_s_per_image": {name: [round(x, 4) for x in t] for name, t in times.items()},
        }
        print(f"{key}: full scene {1 / full_s:6.2f} img/s ({full_s * 1000:6.1f} ms), "
              f"floor {1 / floor_s:6.2f} img/s ({floor_s * 1000:6.1f} ms), "
              f"ratio {full_s / floor_s:.2f} (round medians {median['full'] / median['floor']:.2f}); "
              f"no culling {plain_s * 1000:.1f} ms (ratio {plain_s / floor_s:.2f}); "
              f"floor at the scene's quality ({matched_s * 1000:.1f} ms): "
              f"ratio {full_s / matched_s:.2f}; load {_load()}", flush=True)
    results["load_average_after"] = _load()
    ratio = results["sizes"]["1920x1080"]["ratio_full_to_floor"]
    results["target"] = {"ratio_full_to_floor_1080p_max": 3.0, "met": ratio <= 3.0}
    results["scene_quality"] = {
        "offsamples": int(scene.model.vis.quality.offsamples),
        "shadowsize": int(scene.model.vis.quality.shadowsize),
        "ready_view_left_out": {"room_below_the_table_top": occlusion.under_table,
                                "skybox": occlusion.sky},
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
          f"renderer {gl}; load {results['load_average_before']} -> {results['load_average_after']}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
