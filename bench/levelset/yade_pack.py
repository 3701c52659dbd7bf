#!/usr/bin/env python3
"""Turns a packing of the YADE level-set peer (../shared/bench/peers/lsdem/pack_*.txt: one grain
per line, 'x y z axis_x axis_y axis_z angle shape_index', header '# L=<box width>') into
grainlab input: a grain file for [[load]] format = "grains" ('x y z qw qx qy qz template') and a
scenario with the peer's five superellipsoids, contact law, walls and time step.

    yade_pack.py PACK OUT_DIR [--steps N]
writes OUT_DIR/grains.txt and OUT_DIR/dense.toml (standard library only)."""
import math
import os
import sys

# The peer's shapes (YADE examples/levelSet/discharge.py): half-axes times 1 cm, (eps_e, eps_n).
R_CAR = 0.01
EPS = [(0.1, 0.5), (0.1, 1), (1, 0.5), (1.4, 1.2), (0.4, 1.6)]
AXES = [(0.58, 1, 0.83), (0.42, 1, 0.83), (0.42, 1, 0.83), (0.5, 0.7, 1.0), (0.4, 1.0, 0.8)]
KN, KS, FRICTION_DEG, DENSITY, DT = 1e5, 7e4, 25.0, 2650.0, 3.39e-5


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    pack, out = argv[1], argv[2]
    steps = int(argv[argv.index("--steps") + 1]) if "--steps" in argv else 200
    os.makedirs(out, exist_ok=True)
    width = None
    rows = []
    with open(pack) as f:
        for n, line in enumerate(f, 1):
            if line.startswith("#"):
                width = float(line.split("=")[1])
                continue
            v = line.split()
            if len(v) != 8:
                sys.exit(f"{pack}:{n}: expected 'x y z axis_x axis_y axis_z angle shape_index'")
            x, y, z, ax, ay, az, angle = map(float, v[:7])
            norm = math.sqrt(ax * ax + ay * ay + az * az) or 1.0
            s = math.sin(0.5 * angle) / norm
            rows.append((x, y, z, math.cos(0.5 * angle), ax * s, ay * s, az * s, int(v[7])))
    if width is None:
        sys.exit(f"{pack}: no '# L=' header with the box width")
    with open(os.path.join(out, "grains.txt"), "w") as f:
        f.write(f"# {len(rows)} grains from {os.path.basename(pack)}: x y z qw qx qy qz template\n")
        for r in rows:
            f.write("%.9g %.9g %.9g %.12g %.12g %.12g %.12g s%d\n" % r)
    top = max(r[2] for r in rows) + 3 * R_CAR
    half = width / 2
    walls = [("floor", (0, 0, 0), (0, 0, 1)), ("x_lo", (-half, 0, 0), (1, 0, 0)), ("x_hi", (half, 0, 0), (-1, 0, 0)),
             ("y_lo", (0, -half, 0), (0, 1, 0)), ("y_hi", (0, half, 0), (0, -1, 0))]
    with open(os.path.join(out, "dense.toml"), "w") as f:
        f.write(f"""# {len(rows)} level-set superellipsoids in the YADE peer's nearly settled packing
# ({os.path.basename(pack)}), with the peer's law: linear kn = {KN:g} N/m, ks = {KS:g} N/m,
# friction {FRICTION_DEG:g} deg, local damping 0.6, dt = {DT:g} s, five walls (open box).
[simulation]
dt = {DT}
steps = {steps}
gravity = [0, 0, -9.81]
local_damping = 0.6
domain_min = [{-half - 0.05}, {-half - 0.05}, -0.05]
domain_max = [{half + 0.05}, {half + 0.05}, {top + 0.1}]
[output]
frame_every = 0
history_every = {max(steps // 4, 1)}
checkpoint_every = 0
contacts = false
[contact]
normal = "linear"
tangential = "linear"
damping = "none"
[[material]]
name = "frict"
density = {DENSITY}
normal_stiffness = {KN}
tangential_stiffness = {KS}
friction = {math.tan(math.radians(FRICTION_DEG)):.10f}
""")
        for i, (a, e) in enumerate(zip(AXES, EPS)):
            f.write(f"""[[template]]
name = "s{i}"
kind = "superellipsoid"
semi_axes = [{a[0] * R_CAR:g}, {a[1] * R_CAR:g}, {a[2] * R_CAR:g}]
exponents = [{e[0]}, {e[1]}]
surface_nodes = 1000
""")
        for name, p, n in walls:
            f.write(f"""[[wall]]
name = "{name}"
type = "plane"
point = [{p[0]}, {p[1]}, {p[2]}]
normal = [{n[0]}, {n[1]}, {n[2]}]
material = "frict"
""")
        f.write("""[[load]]
file = "grains.txt"
format = "grains"
frame = "source"      # YADE poses refer to the superellipsoids' own axes
material = "frict"
""")
    print(f"wrote {out}/grains.txt ({len(rows)} grains) and {out}/dense.toml (L = {width:g} m)")


if __name__ == "__main__":
    main(sys.argv)
