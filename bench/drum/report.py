#!/usr/bin/env python3
"""Helpers of bench/run_drum.sh (standard library only). Subcommands:

  start TXT DATA          the two codes' input files hold the same state (ids in file order)
  row WORK T STEPS        best runs at T threads: times, stages, rebuilds, contacts, energies
  speedup WORK            1 -> 2 thread speed-ups (total and per grainlab stage)
  check WORK STEPS        the sanity run pair: contacts (pairs / walls) and energies of both codes
  csv WORK OUT COMMENT    writes the results file from the rows and the check
"""
import csv, json, math, os, re, struct, sys
from array import array

STAGES = ("integrate", "neighbors", "pair_forces", "wall_forces", "scatter")


def history_last(path):
    with open(path) as f:
        rows = list(csv.DictReader(l for l in f if not l.startswith("#")))
    return rows[-1]


def liggghts_log(path, steps):
    """Loop time, thermo row at the last step (by column name), timing breakdown, builds, grid."""
    text = open(path).read()
    out = {"loop": float(re.search(r"Loop time of (\S+) on", text).group(1))}
    header = None
    for line in text.splitlines():
        f = line.split()
        if f[:2] == ["Step", "Atoms"]:
            header = f
        elif header and len(f) == len(header) and f[0] == str(steps):
            out["thermo"] = dict(zip(header, map(float, f)))
    for key in ("Pair", "Neigh", "Comm", "Other"):
        m = re.search(rf"^{key}\s+time \(%\) = (\S+)", text, re.M)
        if m:
            out[key.lower() + "_s"] = float(m.group(1))
    m = re.search(r"Neighbor list builds = (\d+)", text)
    out["builds"] = int(m.group(1)) if m else -1
    m = re.search(r"(\d+) by (\d+) by (\d+) MPI processor grid", text)
    out["grid"] = "x".join(m.groups()) if m else "?"
    return out


def rel(a, b):
    return (a - b) / b if b else float("nan")


def cmd_start(txt, data):
    a = [l.split() for l in open(txt) if l.strip()]
    lines = open(data).read().split("\n")
    i = next(k for k, l in enumerate(lines) if l.strip() == "Atoms")
    b = [l.split() for l in lines[i + 1:] if l.strip()]
    if len(a) != len(b):
        sys.exit(f"start state: {len(a)} spheres in {txt} but {len(b)} in {data}")
    dpos = max(abs(float(p) - float(q)) for ra, rb in zip(a, b) for p, q in zip(ra[:3], rb[4:7]))
    drad = max(abs(float(rb[2]) / 2 - float(ra[3])) / float(ra[3]) for ra, rb in zip(a, b))
    rho = {float(rb[3]) for rb in b}
    mass = sum(4 / 3 * math.pi * float(ra[3]) ** 3 * 2650 for ra in a)
    print(f"  start state: {len(a)} spheres in both files (in order), max |position difference| "
          f"{dpos:.1e} m, max relative radius difference {drad:.1e}, LIGGGHTS density {sorted(rho)}, "
          f"mass {mass:.6g} kg, velocities 0 in both")
    if dpos > 1e-12 or drad > 1e-8 or rho != {2650.0}:
        sys.exit("start state: the two files differ")


def cmd_row(work, t, steps):
    info = json.load(open(f"{work}/out_{t}/best_run.json"))
    h = history_last(f"{work}/out_{t}/best_history.csv")
    lg = liggghts_log(f"{work}/liggghts_{t}.log", steps)
    times = json.load(open(f"{work}/times_{t}.json"))
    s, n = info["stages"], info["particles"]
    g, l = info["loop_time"], lg["loop"]
    ke, re_ = float(h["kinetic_energy"]), float(h["rotational_energy"])
    lke = lg.get("thermo", {}).get("KinEng", float("nan"))
    print(f"  drum, {t} thread(s): grainlab {g:6.2f} s ({n * steps / g:.3g} particle-steps/s), "
          f"LIGGGHTS {l:6.2f} s ({n * steps / l:.3g} particle-steps/s), ratio LIGGGHTS/grainlab = {l / g:.2f}")
    print("      runs [s]: grainlab " + " ".join(f"{x:.2f}" for x in times["grainlab"])
          + "; LIGGGHTS " + " ".join(f"{x:.2f}" for x in times["liggghts"]))
    for k in STAGES:
        v = s[k + "_s"]
        print(f"      {k:12s} {v:7.3f} s {100 * v / g:5.1f} %  {n * steps / max(v, 1e-12):10.3g} particle-steps/s")
    print(f"      grainlab: {info['neighbor_rebuilds']} neighbour rebuilds, {s['final_contacts']} touching contacts "
          f"at the end (pairs + walls), {s['candidate_evaluations'] / steps:.0f} candidate evaluations per step")
    print(f"      LIGGGHTS: {lg['builds']} neighbour builds, processor grid {lg['grid']}, Pair {lg.get('pair_s', 0):.2f} s, "
          f"Neigh {lg.get('neigh_s', 0):.2f} s, Comm {lg.get('comm_s', 0):.2f} s, Other (mesh, walls, integration) {lg.get('other_s', 0):.2f} s")
    print(f"      kinetic energy at step {steps}: grainlab {ke:.5g} J translational (+ {re_:.4g} J rotational), "
          f"LIGGGHTS ke {lke:.5g} J translational ({100 * rel(ke, lke):+.2f} %)")
    row = dict(threads=t, grainlab_s=g, liggghts_s=l, ratio=l / g, gl_ps=n * steps / g, lg_ps=n * steps / l,
               stages={k: s[k + "_s"] for k in STAGES}, rebuilds=info["neighbor_rebuilds"], contacts=s["final_contacts"],
               lg_builds=lg["builds"], lg_grid=lg["grid"], lg_pair_s=lg.get("pair_s"), lg_other_s=lg.get("other_s"),
               gl_ke=ke, gl_rot=re_, lg_ke=lke, gl_runs=times["grainlab"], lg_runs=times["liggghts"])
    with open(f"{work}/rows.jsonl", "a") as f:
        f.write(json.dumps(row) + "\n")


def rows(work):
    return {r["threads"]: r for r in map(json.loads, open(f"{work}/rows.jsonl"))}


def cmd_speedup(work):
    r = rows(work)
    if 1 not in r or 2 not in r:
        return
    a, b = r[1], r[2]
    st = ", ".join(f"{k} {a['stages'][k] / max(b['stages'][k], 1e-12):.2f}" for k in STAGES)
    print(f"  speed-up 1 -> 2 threads: grainlab {a['grainlab_s'] / b['grainlab_s']:.2f}, "
          f"LIGGGHTS {a['liggghts_s'] / b['liggghts_s']:.2f}  (grainlab stages: {st})")


def vtu_array(path, name):
    """An Int64 or Float64 cell array of a grainlab .vtu (raw appended data, UInt64 block sizes)."""
    data = open(path, "rb").read()
    m = re.search(rb'<DataArray type="(\w+)" Name="' + name.encode() + rb'"[^>]*offset="(\d+)"', data)
    base = data.index(b"_", data.index(b"<AppendedData")) + 1
    off = base + int(m.group(2))
    nbytes = struct.unpack_from("<Q", data, off)[0]
    a = array("q" if m.group(1) == b"Int64" else "d")
    a.frombytes(data[off + 8:off + 8 + nbytes])
    return a


def cmd_check(work, steps):
    out = {}
    vtu = f"{work}/check_grainlab/frames/contacts_{steps:012d}.vtu"
    wall = vtu_array(vtu, "wall_contact")
    h = history_last(f"{work}/check_grainlab/history.csv")
    out["gl_walls"], out["gl_pairs"] = int(sum(wall)), len(wall) - int(sum(wall))
    out["gl_ke"], out["gl_rot"] = float(h["kinetic_energy"]), float(h["rotational_energy"])
    lg = liggghts_log(f"{work}/check_liggghts.log", steps)["thermo"]
    out["lg_ke"], out["lg_rot"], out["lg_pairs"] = lg["KinEng"], lg["erot"], int(round(lg["ncn"] / 2))
    dump = open(f"{work}/check_wall_contacts_{steps}.dump").read().split("\n")
    out["lg_walls"] = int(dump[dump.index("ITEM: NUMBER OF ENTRIES") + 1])
    out["steps"] = steps
    gt, lt = out["gl_ke"] + out["gl_rot"], out["lg_ke"] + out["lg_rot"]
    print(f"  check at step {steps} (grainlab 2 threads, LIGGGHTS 1 rank, same start state):")
    print(f"      touching contacts: grainlab {out['gl_pairs']} pairs + {out['gl_walls']} wall = {out['gl_pairs'] + out['gl_walls']}; "
          f"LIGGGHTS {out['lg_pairs']} pairs + {out['lg_walls']} wall = {out['lg_pairs'] + out['lg_walls']}")
    print(f"      kinetic energy [J]: translational grainlab {out['gl_ke']:.5g}, LIGGGHTS {out['lg_ke']:.5g} "
          f"({100 * rel(out['gl_ke'], out['lg_ke']):+.2f} %); rotational grainlab {out['gl_rot']:.4g}, "
          f"LIGGGHTS {out['lg_rot']:.4g} ({100 * rel(out['gl_rot'], out['lg_rot']):+.2f} %); "
          f"total {gt:.5g} vs {lt:.5g} ({100 * rel(gt, lt):+.2f} %)")
    json.dump(out, open(f"{work}/check.json", "w"))


def cmd_csv(work, path, comment):
    r = rows(work)
    with open(path, "w") as f:
        f.write(f"# {comment}\n")
        if os.path.exists(f"{work}/check.json"):
            c = json.load(open(f"{work}/check.json"))
            f.write(f"# check at step {c['steps']}: contacts grainlab {c['gl_pairs']} pairs + {c['gl_walls']} wall, "
                    f"LIGGGHTS {c['lg_pairs']} pairs + {c['lg_walls']} wall; kinetic energy [J] grainlab "
                    f"{c['gl_ke']:.5g} + {c['gl_rot']:.4g} rotational, LIGGGHTS {c['lg_ke']:.5g} + {c['lg_rot']:.4g} rotational\n")
        f.write("threads,grainlab_s,liggghts_s,ratio_liggghts_over_grainlab,grainlab_particle_steps_per_s,"
                "liggghts_particle_steps_per_s," + ",".join(k + "_s" for k in STAGES)
                + ",neighbor_rebuilds,contacts,liggghts_neighbor_builds,liggghts_grid,grainlab_ke,grainlab_rot_e,liggghts_ke\n")
        for t in sorted(r):
            x = r[t]
            f.write(f"{t},{x['grainlab_s']:.4f},{x['liggghts_s']:.4f},{x['ratio']:.4f},{x['gl_ps']:.4g},{x['lg_ps']:.4g},"
                    + ",".join(f"{x['stages'][k]:.4f}" for k in STAGES)
                    + f",{x['rebuilds']},{x['contacts']},{x['lg_builds']},{x['lg_grid']},{x['gl_ke']:.6g},{x['gl_rot']:.6g},{x['lg_ke']:.6g}\n")


if __name__ == "__main__":
    c, a = sys.argv[1], sys.argv[2:]
    if c == "start":
        cmd_start(*a)
    elif c == "row":
        cmd_row(a[0], int(a[1]), int(a[2]))
    elif c == "speedup":
        cmd_speedup(a[0])
    elif c == "check":
        cmd_check(a[0], int(a[1]))
    elif c == "csv":
        cmd_csv(*a)
    else:
        sys.exit(__doc__)
