#!/usr/bin/python3
"""Markdown table of a `grainlab analyze` folder, one row per increment and band: the band's
kind, inclination, the Mohr-Coulomb and Roscoe angles of its band volume (stress.csv), its
orientation against the top platen's lateral motion, its half-maximum thickness in D50, its
confidence, and the stress ratio sigma_1/sigma_3 inside and outside the band volume.

usage: band_table.py DIR        (Debian's python3; prints to stdout)
"""
import csv
import os
import sys


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(l for l in f if not l.startswith("#")))


def num(s, fmt="{:.1f}", scale=1.0):
    return fmt.format(float(s) * scale) if s not in ("", None) else "–"


def table(d):
    bands = read_csv(os.path.join(d, "bands.csv"))
    stress = {(r["from"], r["to"], r["region"]): r for r in read_csv(os.path.join(d, "stress.csv"))}

    def ratio(f, t, region):
        r = stress.get((f, t, region))
        if not r or r["sigma3"] in ("", "0") or float(r["sigma3"]) <= 0:
            return "–"
        return f"{float(r['sigma1']) / float(r['sigma3']):.2f}"

    lines = ["| axial strain [%] | band | inclination [°] | Mohr–Coulomb, band volume [°] | Roscoe, band volume [°] "
             "| orientation [°] | platen motion [°] | orientation − platen [°] | thickness (half max) [D50] "
             "| explained / contrast / core share | σ₁/σ₃ band / outside |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for b in bands:
        f, t = b["from"], b["to"]
        s = stress.get((f, t, "band"), {})
        source = " (peak's band)" if s.get("band_source") == "peak" else ""
        lines.append("| " + " | ".join([
            f"{num(b['axial_strain_from'], scale=100)}–{num(b['axial_strain_to'], scale=100)}",
            b["kind"], num(b["inclination_deg"]), num(s.get("mohr_coulomb_deg")) + source, num(s.get("roscoe_deg")) + source,
            num(b["orientation_deg"]), num(b.get("platen_azimuth_deg")), num(b.get("orientation_from_platen_deg")),
            num(b["thickness_d50"]),
            " / ".join(num(b.get(k), "{:.2f}") for k in ("explained", "contrast", "core_share")),
            f"{ratio(f, t, 'band')} / {ratio(f, t, 'outside')}"]) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    print(table(sys.argv[1]))
