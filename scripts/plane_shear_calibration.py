#!/usr/bin/env python3
"""The micro-shear-tester study's calibration (docs/studies/vane-shear-cell.md#calibration):
plane shear runs ([plane_shear], docs/protocols.md) over a range of the contacts' friction mu,
their steady macroscopic friction mu_macro, and the exponential saturating fit

    mu_macro(mu) = a - (a - b) exp(-mu / c)

(b: mu_macro of frictionless grains, a: its limit at large mu; Taboada et al. 2006) with its
inverse, the mu that gives a target mu_macro.

  plane_shear_calibration.py run SCENARIO DIR --mu 0.1 0.2 ... [--key K ...] [--set K=V ...]
      one run per mu in DIR/mu_<mu>, each key K (default material.0.friction) set to mu. Run it
      again after an interruption: completed runs are kept, an interrupted one goes on from its
      last checkpoint. Runs one after the other; each uses OMP_NUM_THREADS threads.
  plane_shear_calibration.py fit DIR [--target MU_MACRO]
      DIR/calibration.csv (mu, mu_macro_steady, the fit), DIR/calibration.json (a, b, c, their
      rms residual, and mu for the target) and DIR/calibration.png.

GRAINLAB names the binary (default: build/apps/grainlab beside this script's folder).
"""
import argparse
import csv
import glob
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
GRAINLAB = os.environ.get("GRAINLAB", os.path.join(HERE, "..", "build", "apps", "grainlab"))


def die(msg):
    sys.exit(f"plane_shear_calibration: {msg}")


def run_dir(out, mu):
    return os.path.join(out, f"mu_{mu:g}")


def completed(d):
    try:
        with open(os.path.join(d, "run.json")) as f:
            return json.load(f).get("status") == "completed"
    except (OSError, ValueError):
        return False


def run(args):
    if not os.path.isfile(args.scenario):
        die(f"{args.scenario}: no such scenario")
    keys = args.key or ["material.0.friction"]
    for mu in args.mu:
        if mu < 0:
            die(f"--mu {mu}: a friction coefficient is >= 0")
        d = run_dir(args.dir, mu)
        if completed(d):
            print(f"mu = {mu:g}: completed already")
            continue
        sets = [a for k in keys for a in ("--set", f"{k}={mu!r}")] + [a for s in (args.set or []) for a in ("--set", s)]
        ckpts = sorted(glob.glob(os.path.join(d, "checkpoints", "step_*.ckpt")))
        cmd = [GRAINLAB, "run"] + (["--restart", ckpts[-1]] if ckpts else [args.scenario]) + ["-o", d, "-q"] + sets
        print(f"mu = {mu:g}: " + " ".join(cmd), flush=True)
        if subprocess.call(cmd) != 0 or not completed(d):
            die(f"mu = {mu:g}: the run did not complete (see {d}/run.json); run again to go on from its last checkpoint")


def steady_values(out):
    """(mu, mu_macro_steady) of the completed runs in out, by mu."""
    rows = []
    for d in sorted(glob.glob(os.path.join(out, "mu_*"))):
        if not completed(d):
            continue
        with open(os.path.join(d, "history.csv")) as f:
            last = list(csv.DictReader(f))[-1]
        if last.get("stage") != "done":
            continue
        rows.append((float(os.path.basename(d)[3:]), float(last["mu_macro_steady"])))
    return sorted(rows)


def fit_saturating(mu, y):
    """Least squares a, b, c of y = a - (a - b) exp(-mu / c): linear in (a, a - b) for a given
    c, c by a log-spaced scan refined by golden sections. Returns (a, b, c, rms)."""
    n = len(mu)
    if n < 3:
        raise ValueError(f"the fit has three parameters and needs at least 3 runs; got {n}")

    def solve(c):
        e = [math.exp(-m / c) for m in mu]
        # normal equations of y = a * 1 - d * e
        s1, se, see = n, sum(e), sum(v * v for v in e)
        sy, sey = sum(y), sum(v * w for v, w in zip(e, y))
        det = s1 * see - se * se
        if abs(det) < 1e-300:
            return None
        a = (sy * see - se * sey) / det
        d = -(s1 * sey - se * sy) / det
        rss = sum((a - d * v - w) ** 2 for v, w in zip(e, y))
        return rss, a, a - d

    lo, hi = math.log(1e-3), math.log(1e2)
    grid = [lo + (hi - lo) * k / 400 for k in range(401)]
    scored = [(solve(math.exp(g)), g) for g in grid]
    scored = [(s[0], g) for s, g in scored if s is not None]
    best = min(scored)[1]
    a_, b_ = best - (hi - lo) / 400, best + (hi - lo) / 400
    phi = (math.sqrt(5) - 1) / 2
    for _ in range(80):
        x1, x2 = b_ - phi * (b_ - a_), a_ + phi * (b_ - a_)
        if solve(math.exp(x1))[0] < solve(math.exp(x2))[0]:
            b_ = x2
        else:
            a_ = x1
    c = math.exp(0.5 * (a_ + b_))
    rss, a, b = solve(c)
    return a, b, c, math.sqrt(rss / n)


def inverse(a, b, c, target):
    """mu with mu_macro(mu) = target, or None outside (b, a)."""
    if not (min(a, b) < target < max(a, b)):
        return None
    return -c * math.log((a - target) / (a - b))


def fit(args):
    rows = steady_values(args.dir)
    if not rows:
        die(f"{args.dir}: no completed plane shear runs (mu_*/ with history.csv ending in stage done)")
    mu = [r[0] for r in rows]
    y = [r[1] for r in rows]
    try:
        a, b, c, rms = fit_saturating(mu, y)
    except ValueError as e:
        die(str(e))
    res = {"model": "mu_macro = a - (a - b) exp(-mu / c)", "a": a, "b": b, "c": c, "rms_residual": rms,
           "runs": [{"mu": m, "mu_macro_steady": v} for m, v in rows]}
    if args.target is not None:
        res["target_mu_macro"] = args.target
        res["mu_for_target"] = inverse(a, b, c, args.target)
    with open(os.path.join(args.dir, "calibration.json"), "w") as f:
        json.dump(res, f, indent=2)
    with open(os.path.join(args.dir, "calibration.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mu", "mu_macro_steady", "mu_macro_fit"])
        for m, v in rows:
            w.writerow([m, v, a - (a - b) * math.exp(-m / c)])
    print(f"mu_macro = {a:.4g} - ({a:.4g} - {b:.4g}) exp(-mu / {c:.4g}), rms residual {rms:.3g} over {len(rows)} runs")
    if args.target is not None:
        m = res["mu_for_target"]
        print(f"mu for mu_macro = {args.target:g}: " + (f"{m:.4g}" if m is not None else "outside the fitted range"))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib not found: no calibration.png; run with /usr/bin/python3)")
        return
    fig, ax = plt.subplots(figsize=(5, 3.6))
    xs = [max(mu) * 1.1 * k / 200 for k in range(201)]
    ax.plot(xs, [a - (a - b) * math.exp(-x / c) for x in xs], "-", label=f"fit: a = {a:.3f}, b = {b:.3f}, c = {c:.3f}")
    ax.plot(mu, y, "o", label="plane shear runs")
    if args.target is not None and res["mu_for_target"] is not None:
        ax.axhline(args.target, ls=":", c="gray")
        ax.axvline(res["mu_for_target"], ls=":", c="gray")
    ax.set_xlabel("contact friction μ [-]")
    ax.set_ylabel("steady μ_macro = τ/σ [-]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.dir, "calibration.png"), dpi=150)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("scenario")
    r.add_argument("dir")
    r.add_argument("--mu", type=float, nargs="+", required=True)
    r.add_argument("--key", action="append", help="a key set to mu (repeat for several; default material.0.friction)")
    r.add_argument("--set", action="append", help="another override K=V for every run")
    f = sub.add_parser("fit")
    f.add_argument("dir")
    f.add_argument("--target", type=float, help="a mu_macro to find mu for")
    args = p.parse_args()
    (run if args.cmd == "run" else fit)(args)


if __name__ == "__main__":
    main()
