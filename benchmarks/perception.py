"""Cost of one head-camera frame (render 320x240 RGB-D plus detection) and of one motion-tracker reading.

Pinned to one core (and one thread for OpenCV and BLAS). The robot's head sweeps
slowly (pan +-0.3 rad) while the world steps at 100 Hz, so that every frame differs; the
camera renders, segments, fits and reports each frame. Prints the position errors of
the detections against the simulator's ground truth, and the medians:

    camera_frame_ms: X      render + detection
    camera_render_ms: ...   MuJoCo's RGB-D render alone (beside it, mujoco.Renderer's two renders)
    camera_detect_ms: ...   segmentation, back-projection, fits, tutor parts, POM report
    tracker_frame_ms: Y     MotionTracker.sense() with a reading due

Run: python benchmarks/perception.py [--frames 100] [--scene stacking|catalogue] [--seed 0]
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from tutelage.description.objects import bottle, box, candle, candle_holder, cylinder, glass  # noqa: E402
from tutelage.description.robot import builtin_humanoid  # noqa: E402
from tutelage.description.tutor import builtin_tutor  # noqa: E402
from tutelage.memory.pom import PersistentObjectMemory  # noqa: E402
from tutelage.perception.head_camera import HeadCamera  # noqa: E402
from tutelage.perception.motion_tracker import MotionTracker  # noqa: E402
from tutelage.perception.proprioception import JointEncoders  # noqa: E402
from tutelage.rendering import mujoco  # noqa: E402
from tutelage.scenarios.scene import BLUE, GREEN, RED, YELLOW, Region, SceneDescription, place, stacking_scene  # noqa: E402
from tutelage.scenarios.world import World  # noqa: E402


def catalogue_scene(seed: int) -> SceneDescription:
    """Every kind of object of the catalogue on the table: eight colours."""
    objects = [
        cylinder("red", 0.028, 0.08, RED),
        cylinder("green", 0.032, 0.10, GREEN),
        box("blue", (0.05, 0.07, 0.06), BLUE),
        cylinder("yellow", 0.03, 0.07, YELLOW),
        candle(),
        candle_holder(),
        glass(),
        bottle(),
    ]
    return place(objects, {o.name: Region((0.30, 0.62), (-0.35, 0.35)) for o in objects}, seed, min_gap=0.01)


def two_renders(renderer: mujoco.Renderer, world: World, camera: str) -> tuple[np.ndarray, np.ndarray]:
    """The same images as `World.render`, the way mujoco.Renderer makes them: one render for the
    colour, another for the depth (the peer of `RgbdRenderer`, measured beside it)."""
    renderer.update_scene(world.data, camera=camera)
    for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
        renderer.scene.flags[flag] = 0
    rgb = renderer.render().copy()
    renderer.enable_depth_rendering()
    renderer.update_scene(world.data, camera=camera)
    depth = renderer.render().copy()
    renderer.disable_depth_rendering()
    return rgb, depth


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--scene", choices=["stacking", "catalogue"], default="stacking")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    cv2.setNumThreads(1)

    robot = builtin_humanoid()
    scene = stacking_scene(args.seed) if args.scene == "stacking" else catalogue_scene(args.seed)
    world = World(robot, scene, tutor=builtin_tutor())
    pom = PersistentObjectMemory(robot, known_objects=scene.objects)
    encoders = JointEncoders(world, pom)
    camera = HeadCamera(world, pom)
    tracker = MotionTracker(world, PersistentObjectMemory(robot, known_objects=scene.objects))
    pan = world.joint_names.index(robot.head.pan_joint)
    peer = mujoco.Renderer(world.model, camera.intrinsics.height, camera.intrinsics.width)
    targets = world.joint_positions()

    render_ms, detect_ms, tracker_ms, found, errors, two_renders_ms = [], [], [], [], [], []
    for frame in range(args.frames + 1):  # the first frame warms the renderer up and is not counted
        targets[pan] = 0.3 * math.sin(2.0 * math.pi * frame / 50.0)
        for _ in range(10):  # 0.1 s at 100 Hz between camera frames
            world.step(targets)
            encoders.sense()
            started = time.perf_counter()
            tracker.sense()
            tracker_ms.append(1e3 * (time.perf_counter() - started))
        started = time.perf_counter()
        two_renders(peer, world, camera.camera)
        two_renders_ms.append(1e3 * (time.perf_counter() - started))
        started = time.perf_counter()
        rgb, depth = camera.render()
        rendered = time.perf_counter()
        result = camera.detect(rgb, depth, pom.tree.pose(camera.optical_frame), world.time)
        camera.report(result)
        done = time.perf_counter()
        if frame > 0:
            render_ms.append(1e3 * (rendered - started))
            detect_ms.append(1e3 * (done - rendered))
            found.append(len(result.objects()))
            errors += [
                float(np.linalg.norm(d.position - world.object_pose(name).position))
                for name, d in result.objects().items()
            ]

    total = [r + d for r, d in zip(render_ms, detect_ms, strict=True)]
    print(
        f"scene: {args.scene} (seed {args.seed}), {len(scene.objects)} objects, {args.frames} frames 320x240, one core"
    )
    print(f"objects found per frame: median {statistics.median(found)} of {len(scene.objects)}")
    median, worst = 100 * statistics.median(errors), 100 * max(errors)
    print(f"position error against ground truth: median {median:.2f} cm, max {worst:.2f} cm")
    print(f"camera_frame_ms: {statistics.median(total):.1f}")
    print(f"camera_render_ms: {statistics.median(render_ms):.1f}   (mujoco.Renderer, one render per image: "
          f"{statistics.median(two_renders_ms[1:]):.1f})")
    print(f"camera_detect_ms: {statistics.median(detect_ms):.1f}")
    print(f"camera_rate_hz: {1e3 / statistics.median(total):.0f}")
    print(f"tracker_frame_ms: {statistics.median(tracker_ms):.3f}")


if __name__ == "__main__":
    main()
