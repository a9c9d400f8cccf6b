#!/usr/bin/env python3
"""numpy + scipy baseline of the formation law, for scripts/bench_sim.sh.

Usage: python3 scripts/formation_numpy.py N STEPS [TALK_EVERY [START]]

N robots start scattered uniformly over a square of side 1.2*sqrt(N) (the density
examples/sim_throughput.rs uses) with headings in [0, pi) and speeds in [V_m, V_M],
and build a grid formation (spacing 1 m, ceil(sqrt(N)) columns) along +x. There are
no obstacles. Each of the STEPS steps of dt = 0.01 s does what docs/algorithm.md
describes, written with whole-array numpy operations:

  * every 10th step (T_c = 0.1 s, never at t = 0) a talk: neighbours within
    r_c = 2 m come from scipy's cKDTree, and the four consensus variables (heading,
    speed, reference point x and y) all become the mean over self and neighbours,
    computed at once as one sparse (I + A) product divided by 1 + degree;
  * the bang-bang law: slot h_i, fictitious target g_i, speed V_M or V_m, turn
    w_max times the sign of the angle from the heading to g_i - z_i (+1 when the
    target is exactly behind);
  * the exact zero-order-hold unicycle step (sin and cos, no Euler), the heading
    wrapped to (-pi, pi].

Only the stepping loop is timed. It prints one line,

  numpy n=N steps=STEPS <seconds> s  <rate> M robot-steps/s

and scripts/bench_sim.sh reads the number in front of "M robot-steps".

TALK_EVERY (default 10) sets T_c = TALK_EVERY * dt. START = "slots" instead of the
default "scattered" starts the robots as scenarios/swarm_10k.toml does: around the
slots of a grid of 0.5 m spacing, each within 0.2 m of its slot (the
`initial.mode = "around_slots"` of the scenarios), so that the cost per step can be
compared with `formation-sim simulate scenarios/swarm_10k.toml` at the same density
and talk rate.
"""

import math
import sys
import time

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

# The seed paper's Table 1 values, as in the shipped scenarios.
V_MAX = 1.5  # V_M, m/s
V_MIN = 0.2  # V_m, m/s
W_MAX = 2.0  # w_max, rad/s
COMM_RANGE = 2.0  # r_c, m
DT = 0.01  # s
TALK_EVERY = 10  # T_c / dt
LOOKAHEAD = 2.0 * V_MAX / W_MAX  # c, m
TWO_PI = 2.0 * math.pi


def grid_offsets(n, spacing=1.0):
    """The configuration vector of a grid formation: row k of the grid sits k spacings
    behind the front row (X), column j is j spacings to the left (Y)."""
    cols = math.ceil(math.sqrt(n))
    i = np.arange(n)
    return -(i // cols) * spacing, (i % cols) * spacing


def talk(x, y, cons):
    """One synchronous consensus update of the (n, 4) array `cons`: each row becomes
    the mean of itself and its neighbours' rows (|z_i - z_j| <= r_c), all computed
    from the old values."""
    n = len(x)
    pairs = cKDTree(np.column_stack((x, y))).query_pairs(
        COMM_RANGE, output_type="ndarray"
    )
    me = np.arange(n)
    rows = np.concatenate((pairs[:, 0], pairs[:, 1], me))
    cols = np.concatenate((pairs[:, 1], pairs[:, 0], me))
    adj = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    size = np.bincount(rows, minlength=n)  # m_i = 1 + |N_i|
    return (adj @ cons) / size[:, None]


def run(x, y, th, v, ox, oy, steps, talk_every=TALK_EVERY):
    """Runs `steps` steps from the given poses towards offsets (ox, oy); returns the
    final (x, y, th, cons) and the seconds the loop took."""
    cons = np.column_stack((th, v, x, y))  # heading, speed, ref x, ref y at t = 0
    slot_x, slot_y, speed = cons[:, 2] + ox, cons[:, 3] + oy, cons[:, 1]
    start = time.perf_counter()
    for s in range(steps):
        if s > 0 and s % talk_every == 0:
            cons = talk(x, y, cons)
            # Between talks the reference point and the agreed speed are constant.
            slot_x, slot_y, speed = cons[:, 2] + ox, cons[:, 3] + oy, cons[:, 1]
        t = s * DT
        # Formation law, frame of travel = the x axis.
        h = slot_x + t * speed
        behind = x <= h
        target_x = np.where(behind, h, x) + LOOKAHEAD
        vel = np.where(behind, V_MAX, V_MIN)
        cos_th, sin_th = np.cos(th), np.sin(th)
        dx, dy = target_x - x, slot_y - y
        cross = cos_th * dy - sin_th * dx
        w = W_MAX * np.sign(cross)
        w[(cross == 0.0) & (cos_th * dx + sin_th * dy < 0.0)] = W_MAX
        # Exact step with (v, w) held over dt: an arc, or a segment where w = 0.
        th_next = th + w * DT
        turning = w != 0.0
        radius = vel / np.where(turning, w, 1.0)
        x = np.where(
            turning, x + radius * (np.sin(th_next) - sin_th), x + vel * cos_th * DT
        )
        y = np.where(
            turning, y - radius * (np.cos(th_next) - cos_th), y + vel * sin_th * DT
        )
        th = np.where(th_next > math.pi, th_next - TWO_PI, th_next)
        th = np.where(th <= -math.pi, th + TWO_PI, th)
    return (x, y, th, cons), time.perf_counter() - start


def main(argv):
    if len(argv) not in (3, 4, 5):
        sys.exit(f"usage: {argv[0]} N STEPS [TALK_EVERY [scattered|slots]]")
    n, steps = int(argv[1]), int(argv[2])
    talk_every = int(argv[3]) if len(argv) > 3 else TALK_EVERY
    start = argv[4] if len(argv) > 4 else "scattered"
    if n < 1 or steps < 1 or talk_every < 1 or start not in ("scattered", "slots"):
        sys.exit("N, STEPS and TALK_EVERY must be at least 1; START scattered or slots")
    rng = np.random.default_rng(1)
    if start == "scattered":
        side = 1.2 * math.sqrt(n)
        x, y = rng.uniform(0.0, side, n), rng.uniform(0.0, side, n)
        ox, oy = grid_offsets(n)
    else:
        ox, oy = grid_offsets(n, spacing=0.5)
        r, a = 0.2 * np.sqrt(rng.uniform(0.0, 1.0, n)), rng.uniform(0.0, TWO_PI, n)
        x, y = ox + r * np.cos(a), oy + r * np.sin(a)
    th, v = rng.uniform(0.0, math.pi, n), rng.uniform(V_MIN, V_MAX, n)
    _, elapsed = run(x, y, th, v, ox, oy, steps, talk_every)
    rate = n * steps / elapsed / 1e6
    print(f"numpy n={n} steps={steps} {elapsed:.3f} s  {rate:.2f} M robot-steps/s")


if __name__ == "__main__":
    main(sys.argv)
