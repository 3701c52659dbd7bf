#!/usr/bin/env python3
"""How far apart the neighbours of the flowed state started (standard library only).

    mixing.py START.csv END.csv L GAP

START.csv and END.csv are `grainlab export --format csv` tables (id,x,y,z,...,radius) of the
same run at two steps; L is the edge of the fully periodic cubic box [m] (the box starts at
0); GAP [m] is the largest surface gap of a pair counted as neighbours (the neighbour skin
gives the pairs of the neighbour list). For the neighbour pairs of each table it prints their
count, the mean and median |id_a - id_b| (after a restart the storage is in id order, so this
is the distance in memory of the pairs that the force loop reads, in slots) and, for END, how
far apart (minimum image) the two grains of a pair were at START, in mean diameters, and
the mean |slot_a - slot_b| the same pairs would have after a re-sort of the END state (a copy
of grainlab's layered Morton order, src/core/spatial_order.cpp, cells of 2 x largest radius).
"""
import math
import sys


def read(path):
    rows = {}
    with open(path) as f:
        head = [h.split(" [")[0] for h in f.readline().strip().split(",")]  # names without units
        ix, iy, iz, ir, iid = (head.index(k) for k in ("x", "y", "z", "radius", "id"))
        for line in f:
            p = line.split(",")
            rows[int(p[iid])] = (float(p[ix]), float(p[iy]), float(p[iz]), float(p[ir]))
    return rows


def near_pairs(rows, L, gap):
    r_max = max(v[3] for v in rows.values())
    h = 2 * r_max + gap
    n = max(3, int(L / h))
    h = L / n
    cells = {}
    for i, (x, y, z, r) in rows.items():
        key = (int(x / h) % n, int(y / h) % n, int(z / h) % n)
        cells.setdefault(key, []).append(i)
    pairs = []
    for (cx, cy, cz), members in cells.items():
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    other = cells.get(((cx + dx) % n, (cy + dy) % n, (cz + dz) % n))
                    if not other:
                        continue
                    for i in members:
                        xi, yi, zi, ri = rows[i]
                        for j in other:
                            if j <= i:
                                continue
                            xj, yj, zj, rj = rows[j]
                            ddx = xi - xj; ddx -= L * round(ddx / L)
                            ddy = yi - yj; ddy -= L * round(ddy / L)
                            ddz = zi - zj; ddz -= L * round(ddz / L)
                            if ddx * ddx + ddy * ddy + ddz * ddz < (ri + rj + gap) ** 2:
                                pairs.append((i, j))
    return pairs


def dist(a, b, L):
    s = 0.0
    for k in range(3):
        d = a[k] - b[k]
        d -= L * round(d / L)
        s += d * d
    return math.sqrt(s)


def spread2(v):
    v &= 0xfffff
    v = (v | v << 16) & 0x0000ffff0000ffff
    v = (v | v << 8) & 0x00ff00ff00ff00ff
    v = (v | v << 4) & 0x0f0f0f0f0f0f0f0f
    v = (v | v << 2) & 0x3333333333333333
    v = (v | v << 1) & 0x5555555555555555
    return v


def sorted_slots(rows):
    """Slot of each id after grainlab's sort_storage (input in id order, ties in id order)."""
    ids = sorted(rows)
    cell = 2 * max(v[3] for v in rows.values())
    lo = [min(rows[i][k] for i in ids) for k in range(3)]
    hi = [max(rows[i][k] for i in ids) for k in range(3)]
    axis = 0
    for k in (1, 2):
        if hi[k] - lo[k] > hi[axis] - lo[axis]:
            axis = k
    u, v = (axis + 1) % 3, (axis + 2) % 3
    c = lambda i, k: int(max(0.0, math.floor((rows[i][k] - lo[k]) / cell)))
    keyed = sorted(((min(c(i, axis), 0xffffff) << 40) | spread2(c(i, u)) | (spread2(c(i, v)) << 1), rank, i)
                   for rank, i in enumerate(ids))
    return {i: slot for slot, (_, _, i) in enumerate(keyed)}


def main():
    start, end, L, gap = read(sys.argv[1]), read(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    d_mean = 2 * sum(v[3] for v in start.values()) / len(start)
    for name, rows in (("start", start), ("end", end)):
        pairs = near_pairs(rows, L, gap)
        did = sorted(abs(i - j) for i, j in pairs)
        line = (f"{name:5s}: {len(pairs)} neighbour pairs (gap < {gap:g} m), |id_a - id_b| mean {sum(did) / len(did):.0f}, "
                f"median {did[len(did) // 2]}, share > 1000: {sum(d > 1000 for d in did) / len(did):.3f}")
        if name == "end":
            d0 = sorted(dist(start[i], start[j], L) / d_mean for i, j in pairs)
            line += (f"; distance at start [mean diameters]: mean {sum(d0) / len(d0):.1f}, median {d0[len(d0) // 2]:.1f}, "
                     f"share > 5: {sum(d > 5 for d in d0) / len(d0):.3f}, share > 10: {sum(d > 10 for d in d0) / len(d0):.3f}")
        if name == "end":
            slot = sorted_slots(rows)
            ds = sorted(abs(slot[i] - slot[j]) for i, j in pairs)
            line += (f"; after a re-sort: |slot_a - slot_b| mean {sum(ds) / len(ds):.0f}, median {ds[len(ds) // 2]}, "
                     f"share > 1000: {sum(d > 1000 for d in ds) / len(ds):.3f}")
        print(line)
    print(f"(box {L:g} m = {L / d_mean:.1f} mean diameters; {len(start)} grains; "
          f"random pairs: mean |id_a - id_b| ~ {len(start) / 3:.0f}, mean distance ~ {0.96 * L / 2 / d_mean:.1f} diameters)")


if __name__ == "__main__":
    main()
