#!/usr/bin/env python3
"""How deep the clearance dips at a convex corner, against the corner's angle.

One robot travels +x along y = -1.5 and meets the vertical front face (x = 6) of a
quadrilateral whose top vertex V = (6, 3) has interior angle alpha. It enters AVOID,
follows the face up at d_o, rounds V and goes on along the next edge. For each alpha
and each avoidance law this runs `formation-sim simulate` (telemetry at every step)
and reports the least and the greatest clearance while the robot's nearest boundary
point is V (the corner dip is d_o minus the least; the greatest is how wide the robot
swings round the corner), the least clearance overall, and when it left AVOID.

    python3 scripts/corner_dip.py            # builds nothing; needs target/release
    python3 scripts/corner_dip.py --markdown # the table README quotes

Only the standard library is used.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(REPO, "target", "release", "formation-sim")
ANGLES = [30, 45, 60, 75, 90, 105, 120, 135, 150]
LAWS = ["sliding", "angle"]
D_O = 0.5
V = (6.0, 3.0)


def polygon(alpha_deg):
    a = math.radians(alpha_deg)
    b = (V[0] + 3.0 * math.sin(a), V[1] - 3.0 * math.cos(a))
    return [(6.0, -3.0), V, b, (b[0], -3.0)]


def scenario(alpha, law):
    pts = ", ".join(f"[{x:.6f}, {y:.6f}]" for x, y in polygon(alpha))
    return f"""name = "corner_{alpha}_{law}"
[sim]
duration = 16.0
dt = 0.01
[formation]
offsets = [[0.0, 0.0]]
[initial]
mode = "explicit"
poses = [[0.0, -1.5, 0.0, 1.0]]
[avoidance]
law = "{law}"
clearance = {D_O}
[render]
fps = 100
[[obstacles]]
polygon = [{pts}]
"""


def closest_on_segment(p, a, b):
    ax, ay = a
    bx, by = b
    tx, ty = bx - ax, by - ay
    s = ((p[0] - ax) * tx + (p[1] - ay) * ty) / (tx * tx + ty * ty)
    s = min(1.0, max(0.0, s))
    return (ax + tx * s, ay + ty * s)


def nearest_is_vertex(p, poly):
    best, point = float("inf"), None
    for k in range(len(poly)):
        q = closest_on_segment(p, poly[k], poly[(k + 1) % len(poly)])
        d = math.dist(p, q)
        if d < best - 1e-12:
            best, point = d, q
    return math.dist(point, V) < 1e-9


def measure(alpha, law, work):
    path = os.path.join(work, f"c{alpha}_{law}.toml")
    out = os.path.join(work, f"o{alpha}_{law}")
    with open(path, "w") as f:
        f.write(scenario(alpha, law))
    subprocess.run([BIN, "simulate", path, "--out", out, "--force"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    poly = polygon(alpha)
    at_v, wide, left = float("inf"), float("-inf"), None
    was_avoid = False
    with open(os.path.join(out, "telemetry.csv")) as f:
        for row in csv.DictReader(f):
            avoid = row["mode"] == "AVOID"
            if was_avoid and not avoid and left is None:
                left = float(row["t"])
            was_avoid = was_avoid or avoid
            if avoid:
                p = (float(row["x"]), float(row["y"]))
                if nearest_is_vertex(p, poly):
                    at_v = min(at_v, float(row["clearance"]))
                    wide = max(wide, float(row["clearance"]))
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)["obstacles"]
    return at_v, wide, s["min_clearance"], s["collisions"], left


def main():
    if not os.path.exists(BIN):
        sys.exit(f"{BIN} is missing: run `cargo build --release` first")
    markdown = "--markdown" in sys.argv
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for law in LAWS:
            for alpha in ANGLES:
                rows.append((law, alpha) + measure(alpha, law, work))
    if markdown:
        print("| law | corner angle | clearance rounding the corner (least – greatest) | dip below d_o | least clearance of the run | collisions | left AVOID at |")
        print("|---|---|---|---|---|---|---|")
    for law, alpha, at_v, wide, least, coll, left in rows:
        dip = D_O - at_v if math.isfinite(at_v) else float("nan")
        left_s = f"{left:.2f} s" if left is not None else "never"
        at_s = f"{at_v:.3f} – {wide:.3f} m" if math.isfinite(at_v) else "never nearest"
        dip_s = (f"{dip * 100:.1f} cm" if dip > 0 else "none") if math.isfinite(dip) else "-"
        if markdown:
            print(f"| {law} | {alpha}° | {at_s} | {dip_s} | {least:.3f} m | {coll} | {left_s} |")
        else:
            print(f"{law:8} {alpha:4d}°  at corner {at_s:>12}  dip {dip_s:>8}  least {least:.3f} m  collisions {coll}  left AVOID {left_s}")


if __name__ == "__main__":
    main()
