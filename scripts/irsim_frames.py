"""IR-SIM's cost per saved frame, for the side-by-side render benchmark
(scripts/bench_render.sh): 5 differential-drive robots heading past one disc
obstacle, as in scenarios/delta_obstacle.toml, drawn by IR-SIM's matplotlib renderer
and saved as one 1280x720 PNG per step. Usage: python irsim_frames.py FRAMES OUTDIR
Prints the seconds per saved frame (simulation step, drawing and PNG included)."""

import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import irsim  # noqa: E402

WORLD = """world:
  height: 12
  width: 24
  step_time: 0.1
  sample_time: 0.1
  offset: [0, 0]
  collision_mode: 'stop'
  control_mode: 'auto'

robot:
  - number: 5
    distribution: {name: 'manual'}
    kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.2}
    state: [[1, 4, 0], [1, 5, 0], [1, 6, 0], [1, 7, 0], [1, 8, 0]]
    goal: [[23, 4, 0], [23, 5, 0], [23, 6, 0], [23, 7, 0], [23, 8, 0]]
    behavior: {name: 'dash'}
    vel_max: [1.5, 2.0]

obstacle:
  - shape: {name: 'circle', radius: 1.5}
    state: [12, 6, 0]
"""


def main() -> None:
    frames = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    out = sys.argv[2] if len(sys.argv) > 2 else "irsim_frames"
    os.makedirs(out, exist_ok=True)
    world = os.path.join(out, "world.yaml")
    with open(world, "w") as f:
        f.write(WORLD)
    env = irsim.make(world, display=False)
    fig = env._env_plot.fig
    fig.set_size_inches(12.8, 7.2)
    t0 = time.perf_counter()
    for k in range(frames):
        env.step()
        env.render(0.0)
        fig.savefig(os.path.join(out, f"frame_{k:06d}.png"), dpi=100)
    el = time.perf_counter() - t0
    env.end(0)
    print(f"irsim {frames} frames {el:.2f} s {el / frames * 1000:.1f} ms per saved frame")


if __name__ == "__main__":
    main()
