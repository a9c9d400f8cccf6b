#!/usr/bin/env python3
"""The scaling study's figure and table: time to build the formation against swarm size.

Usage: python3 scripts/scaling_study.py SWEEP_DIR [OUT.png]

SWEEP_DIR is the output of `formation-sim sweep sweeps/scaling.toml`. For each swarm size
n it takes the runs' `converged_at` and compares it with two properties of the
communication graph over the formation's slots (grid, 0.5 m spacing, ceil(sqrt(n))
columns, r_c = 2 m, talks every 0.02 s, as in scenarios/swarm_10k.toml):

  * the diameter in hops (breadth-first search from the corners), and
  * the consensus relaxation time: the update x <- D^-1 (I + A) x contracts the
    disagreement by |lambda_2| per talk, so 1/(1 - |lambda_2|) talks, times T_c, is the
    time it takes to shrink by e.

  * the along-track catch-up: the reference point the robots agree on is the mean of
    their starting positions, and a grid's offsets start at robot 1 (the front corner),
    so every slot ends |mean X| behind where its robot started. In x_axis mode a robot
    falls back only by running at V_m while its slot moves at the agreed speed, about
    (V_M + V_m)/2, so the whole swarm needs |mean X| / ((V_M - V_m)/2) seconds.

It also gives all three for n = 10^5, which is not in the sweep (README, "Studies").
Needs numpy, scipy and matplotlib.
"""

import csv
import math
import sys
from collections import defaultdict, deque

import numpy as np
from scipy.sparse import csr_matrix, diags
from scipy.sparse.linalg import eigs
from scipy.spatial import cKDTree

SPACING, COMM_RANGE, COMM_PERIOD = 0.5, 2.0, 0.02
V_MAX, V_MIN = 1.5, 0.2


def slots(n):
    cols = math.ceil(math.sqrt(n))
    i = np.arange(n)
    return np.column_stack((-(i // cols) * SPACING, (i % cols) * SPACING))


def graph(n):
    pts = slots(n)
    pairs = cKDTree(pts).query_pairs(COMM_RANGE * (1 + 1e-12), output_type="ndarray")
    rows = np.concatenate((pairs[:, 0], pairs[:, 1], np.arange(n)))
    cols = np.concatenate((pairs[:, 1], pairs[:, 0], np.arange(n)))
    return csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))


def diameter(adj):
    n = adj.shape[0]
    ind, ptr = adj.indices, adj.indptr
    cols = math.ceil(math.sqrt(n))
    best = 0
    for src in {0, cols - 1, n - 1, n - cols}:
        dist = np.full(n, -1)
        dist[src] = 0
        q = deque([src])
        while q:
            i = q.popleft()
            for j in ind[ptr[i]:ptr[i + 1]]:
                if dist[j] < 0:
                    dist[j] = dist[i] + 1
                    q.append(j)
        best = max(best, int(dist.max()))
    return best


def catch_up(n):
    """Seconds the grid needs to fall back by |mean X| at V_m behind its slots."""
    return abs(slots(n)[:, 0].mean()) / ((V_MAX - V_MIN) / 2)


def relaxation_talks(adj):
    n = adj.shape[0]
    if n < 3:
        return 1.0
    w = diags(1.0 / np.asarray(adj.sum(axis=1)).ravel()) @ adj
    k = min(4, n - 2)
    vals = eigs(w, k=k, which="LM", return_eigenvectors=False, tol=1e-9, maxiter=100000)
    mags = sorted(np.abs(vals), reverse=True)
    return 1.0 / (1.0 - mags[1])


def main():
    sweep = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else "docs/studies/scaling.png"
    times = defaultdict(list)
    for row in csv.DictReader(open(f"{sweep}/runs.csv")):
        if row["converged"] == "true":
            times[int(row["formation.count"])].append(float(row["converged_at"]))
    sizes = sorted(times)
    table = []
    for n in sizes + [100000]:
        adj = graph(n)
        tau = relaxation_talks(adj) * COMM_PERIOD
        t = times.get(n)
        table.append((n, diameter(adj), tau, catch_up(n), np.median(t) if t else None, t))
    print("| n | diameter (hops) | relaxation time 1/(1-|λ2|)·T_c | along-track catch-up |"
          " converged_at, median (runs) | converged_at − catch-up |")
    print("|---|---|---|---|---|---|")
    for n, d, tau, up, med, t in table:
        shown = f"{med:.1f} s ({', '.join(f'{x:.1f}' for x in t)})" if t else "not in the sweep"
        extra = f"{med - up:.1f} s" if t else "–"
        print(f"| {n} | {d} | {tau:.2f} s | {up:.1f} s | {shown} | {extra} |")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5), dpi=100)
    for n, _, _, _, _, t in table:
        if t:
            ax.scatter([n] * len(t), t, color="tab:blue", s=18, zorder=3)
    ax.plot(sizes, [np.median(times[n]) for n in sizes], color="tab:blue",
            label="time to build the formation (error < 0.05 m), 3 runs each")
    ns = [row[0] for row in table]
    ax.plot(ns, [row[3] for row in table], "-.", color="tab:purple",
            label="along-track catch-up |mean X| / ((V_M − V_m)/2)")
    ax.plot(ns, [row[2] for row in table], "--", color="tab:orange",
            label="consensus relaxation time over the slot graph, 1/(1-|λ2|)·T_c")
    ax.plot(ns, [row[1] * COMM_PERIOD * 10 for row in table], ":", color="tab:green",
            label="graph diameter in hops × 0.2 s")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("robots n (square grid, 0.5 m spacing, r_c = 2 m, T_c = 0.02 s)")
    ax.set_ylabel("seconds")
    ax.set_title("Formation building from around_slots starts: time against swarm size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
