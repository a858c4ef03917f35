"""Benchmark of rtx_sim: camera frame rate, the eye's cost, physics step rate.

Run: ``python bench/bench_rtx_sim.py [--frames 60] [--seconds 5]``. Every figure is printed
with ratios against baselines measured in the same run (the render time of one frame) or
fixed by the thesis (one training sample per second, real time), never against a constant
of this machine.
"""

import argparse
import os
from pathlib import Path
import sys
import time

os.environ.setdefault('MUJOCO_GL', 'egl')
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'src' / 'rtx_sim'))

import numpy as np  # noqa: E402

from rtx_sim import SCENES, Eye, World, commands, poses  # noqa: E402

THESIS_SAMPLE_RATE = 1.0  # Hz: the original grabbed, showed and stored about one image a second


def bench_render(frames):
    out = {}
    for scene in SCENES:
        scenario = '2d' if scene == 'scene_2d' else '3d'
        cmds = poses.teaching_poses(scenario, n=frames)
        with World(scene) as world:
            for cam in world.camera_names:
                arm = cam.split('_')[0]
                names = [n.split('_', 1)[1] for n in world.joint_names(arm)]
                world.render(cam)  # GL context and first upload outside the timing
                t0 = time.perf_counter()
                for cmd in cmds:
                    q = world.joint_positions(arm)
                    part = commands.to_joint(world.arm_kind(arm), cmd)
                    for col, joint in enumerate(('shoulder', 'elbow', 'zed')[: len(cmd)]):
                        q[names.index(joint)] = part[col]
                    world.set_joint_positions(arm, q)
                    world.render(cam)
                out[(scene, cam)] = (time.perf_counter() - t0) / frames
    return out


def bench_eye(repeats):
    img = np.random.default_rng(0).integers(0, 256, (192, 256), dtype=np.uint8)
    out = {}
    for rows, cols in ((12, 16), (24, 32)):
        e = Eye(rows, cols)
        e(img)
        t0 = time.perf_counter()
        for _ in range(repeats):
            e(img)
        out[(rows, cols)] = (time.perf_counter() - t0) / repeats
    return out


def bench_physics(seconds):
    out = {}
    rng = np.random.default_rng(1)
    for scene in SCENES:
        with World(scene) as world:
            periods = round(seconds / world.control_period)
            t0 = time.perf_counter()
            for k in range(periods):
                if k % 50 == 0:
                    for arm in world.arms:
                        lim = world.joint_limits(arm)
                        world.set_targets(arm, rng.uniform(lim[:, 0], lim[:, 1]))
                world.step()
            wall = time.perf_counter() - t0
            out[scene] = (periods / wall, world.time / wall, world.model.opt.timestep)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--frames', type=int, default=60, help='frames per camera')
    parser.add_argument('--seconds', type=float, default=5.0, help='simulated seconds')
    args = parser.parse_args()

    render = bench_render(args.frames)
    base = float(np.median(list(render.values())))
    print(f'Rendering 256 x 192 grey, {args.frames} poses per camera '
          f'(baseline: median frame time of all cameras, {base * 1e3:.1f} ms)')
    print(f'  {"scene / camera":36s} {"ms/frame":>9s} {"fps":>7s} {"x thesis 1 Hz":>14s} '
          f'{"x baseline":>11s}')
    for (scene, cam), t in render.items():
        print(f'  {scene + " / " + cam:36s} {t * 1e3:9.2f} {1 / t:7.1f} '
              f'{(1 / t) / THESIS_SAMPLE_RATE:14.0f} {t / base:11.2f}')

    eye_t = bench_eye(2000)
    print('Eye (block averages of a 192 x 256 image)')
    print(f'  {"eye":8s} {"us/image":>9s} {"/ render time":>14s}')
    for (rows, cols), t in eye_t.items():
        print(f'  {f"{rows}x{cols}":8s} {t * 1e6:9.1f} {t / base:14.4f}')

    phys = bench_physics(args.seconds)
    print(f'Physics ({args.seconds:g} s simulated, 10 ms control periods, random targets)')
    print(f'  {"scene":10s} {"periods/s":>10s} {"x real time":>12s} {"steps/s":>10s} '
          f'{"period / render":>16s}')
    for scene, (rate, rtf, dt) in phys.items():
        print(f'  {scene:10s} {rate:10.0f} {rtf:12.1f} {rate * 0.01 / dt:10.0f} '
              f'{(1 / rate) / base:16.3f}')


if __name__ == '__main__':
    main()
