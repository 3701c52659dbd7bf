#!/usr/bin/env python3
"""Tables of bench/flowed/run.sh (standard library only).

    report.py add WORK ROUND VARIANT SORT_EVERY OUT LOAD1 OTHERS_CPU   one timed run -> WORK/runs.jsonl
    report.py summary WORK STEPS CSV COMMENT                           best of each variant, ratios, md5s
"""
import hashlib
import json
import sys

STAGES = ("integrate_s", "neighbors_s", "pair_forces_s", "wall_forces_s", "scatter_s")


def add(work, rnd, variant, sort_every, out, load1, others):
    with open(f"{out}/run.json") as f:
        j = json.load(f)
    with open(f"{out}/history.csv", "rb") as f:
        md5 = hashlib.md5(f.read()).hexdigest()
    row = {"round": int(rnd), "variant": variant, "sort_every": int(sort_every), "loop_time": j["loop_time"],
           "neighbor_rebuilds": j["neighbor_rebuilds"], "threads": j["threads"], "particles": j["particles"],
           "steps_done": j["steps_done"], "restart_step": j["restart_step"], "load1": float(load1),
           "others_cpu": float(others), "history_md5": md5}
    row.update({k: j["stages"][k] for k in STAGES})
    row["candidate_evaluations"] = j["stages"]["candidate_evaluations"]
    row["final_contacts"] = j["stages"]["final_contacts"]
    with open(f"{work}/runs.jsonl", "a") as f:
        f.write(json.dumps(row) + "\n")
    print(f"    round {rnd}, sort_every = {sort_every:>7} ({variant:5s}): loop {j['loop_time']:7.3f} s  "
          + "  ".join(f"{k[:-2]} {j['stages'][k]:.3f}" for k in STAGES if k != "wall_forces_s")
          + f"  rebuilds {j['neighbor_rebuilds']}  history md5 {md5[:12]}  (load average {float(load1):.2f}, "
          f"other processes {100 * float(others):.0f} % of the CPUs)")


def median(rows, variant):
    t = sorted(r["loop_time"] for r in rows if r["variant"] == variant)
    return t[len(t) // 2] if len(t) % 2 else 0.5 * (t[len(t) // 2 - 1] + t[len(t) // 2])


def summary(work, steps, csv_path, comment):
    rows = [json.loads(l) for l in open(f"{work}/runs.jsonl")]
    variants = []
    for r in rows:
        if r["variant"] not in variants:
            variants.append(r["variant"])
    best = {v: min((r for r in rows if r["variant"] == v), key=lambda r: r["loop_time"]) for v in variants}
    n = rows[0]["particles"]
    lines = []
    lines.append(f"best of {max(r['round'] for r in rows)} ({n} spheres, {steps} steps from the flowed state at step "
                 f"{rows[0]['restart_step']}, {rows[0]['threads']} threads):")
    for v in variants:
        b = best[v]
        every = ", ".join(f"{r['loop_time']:.3f}" for r in rows if r["variant"] == v)
        lines.append(f"  sort_every = {b['sort_every']:>7} ({v:5s}): loop time {b['loop_time']:.3f} s "
                     f"({n * steps / b['loop_time']:.3g} particle-steps/s; runs: {every}; median {median(rows, v):.3f})")
        lines.append("        " + "  ".join(f"{k[:-2]} {b[k]:.3f} s" for k in STAGES)
                     + f"  |  rebuilds {b['neighbor_rebuilds']}, candidates/step {b['candidate_evaluations'] / steps:.0f}, "
                     f"touching contacts at the end {b['final_contacts']}")
    ref = best.get("none")
    if ref:
        for v in variants:
            if v == "none":
                continue
            b = best[v]
            lines.append(f"  ratio no-sort / sort_every = {b['sort_every']} ({v}): {ref['loop_time'] / b['loop_time']:.3f} "
                         f"(of the medians {median(rows, 'none') / median(rows, v):.3f});  per stage (best runs): "
                         + "  ".join(f"{k[:-2]} {ref[k] / b[k]:.2f}" for k in STAGES if b[k] > 0.02 * b["loop_time"]))
    md5s = sorted({r["history_md5"] for r in rows})
    if len(md5s) == 1:
        lines.append(f"  history.csv identical in all {len(rows)} runs (md5 {md5s[0]})")
    else:
        lines.append("  history.csv DIFFERS between runs: " + ", ".join(f"{r['variant']}/{r['round']} {r['history_md5']}" for r in rows))
    lines.append(f"  load average at the start of the runs {min(r['load1'] for r in rows):.2f}-{max(r['load1'] for r in rows):.2f}; "
                 f"other processes used {100 * min(r['others_cpu'] for r in rows):.0f}-{100 * max(r['others_cpu'] for r in rows):.0f} % "
                 "of the CPUs during the runs")
    print("\n".join(lines))
    cols = ["round", "variant", "sort_every", "threads", "loop_time", *STAGES, "neighbor_rebuilds",
            "candidate_evaluations", "final_contacts", "load1", "others_cpu", "history_md5"]
    with open(csv_path, "w") as f:
        f.write(f"# {comment}\n")
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join(f"{r[c]:.4f}" if isinstance(r[c], float) else str(r[c]) for c in cols) + "\n")
    return 0 if len(md5s) == 1 else 1


if __name__ == "__main__":
    if sys.argv[1] == "add":
        add(*sys.argv[2:9])
    elif sys.argv[1] == "summary":
        sys.exit(summary(sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]))
    else:
        sys.exit(f"unknown command {sys.argv[1]}")
