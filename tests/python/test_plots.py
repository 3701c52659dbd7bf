#!/usr/bin/python3
"""Figures of scripts/plot_analysis.py on a small synthetic analysis folder: strains in %, lengths
in mm (a run) or in the input's unit (grain tables), strain ranges in titles, units on every
axis and colour bar, increments without a band kept in the inclination plot.
Usage: test_plots.py (Debian's python3 with matplotlib)."""
import csv
import math
import importlib.util
import json
import os
import shutil
import sys
import tempfile
import unittest

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "plot_analysis.py")
spec = importlib.util.spec_from_file_location("plot_analysis", SCRIPT)
pa = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pa)
spec = importlib.util.spec_from_file_location("plot_pfc3d_study", os.path.join(os.path.dirname(SCRIPT), "plot_pfc3d_study.py"))
ps = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ps)
spec = importlib.util.spec_from_file_location("band_table", os.path.join(os.path.dirname(SCRIPT), "band_table.py"))
bt = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bt)

BANDS = ("from,to,kind,inclination_deg,orientation_deg,thickness_d50,n_band_grains,nx,ny,nz,cx,cy,cz,axial_strain_from,"
         "axial_strain_to,threshold,cone_offset,cone_slope,d50,matched,appeared,vanished,explained,contrast,core_share,"
         "platen_dx,platen_dy,platen_azimuth_deg,orientation_from_platen_deg").split(",")
STRESS = ("from,to,region,n_grains,volume,n_contacts,sxx,syy,szz,sxy,sxz,syz,sigma1,sigma2,sigma3,sigma1_inclination_deg,"
          "p,q,porosity,fabric_xx,fabric_yy,fabric_zz,fabric_xy,fabric_xz,fabric_yz,fabric_anisotropy,coordination,"
          "d1x,d1y,d1z,d3x,d3y,d3z,phi_deg,psi_deg,mohr_coulomb_deg,roscoe_deg,band_source").split(",")
D50 = 0.002  # metres, as in a run's frames


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def band_row(f, t, kind, inc, e0, e1):
    """A bands.csv row; inc None and e0/e1 "" for a row without a band or without strains."""
    plane = [inc, 0, 10, 40, 0.5, 0, 0.866, 0, 0, 0.02] if inc is not None else ["", "", "", 40, "", "", "", "", "", ""]
    # The platen slid along azimuth 20 deg; the band dips towards 0 deg (its orientation).
    return [f, t, kind, *plane, e0, e1, 0.01, "", "", D50, 200, 0, 0, 0.6, 2, 0.8, 1e-6, 3.6e-7, 20, 20]


def stress_row(f, t, region, s1, s3, incl, source="own"):
    """A stress.csv row: principal stresses s1, s3 [Pa], sigma_1 at incl deg from the vertical."""
    row = dict.fromkeys(STRESS, 0)
    row.update({"from": f, "to": t, "region": region, "sigma1": s1, "sigma2": s3, "sigma3": s3,
                "sigma1_inclination_deg": incl, "mohr_coulomb_deg": 62, "roscoe_deg": 52, "band_source": source})
    return [row[k] for k in STRESS]


def make_folder(d, bands, tags, unit="m"):
    """The files plot_analysis.py reads, for increments `tags` of rows `bands`, lengths in metres
    (`unit` is what macroscopic.json records: "m" for a run's frames, None for grain tables)."""
    os.makedirs(d)
    kind = {f"{b[0]}_{b[1]}": b[2] for b in bands}
    write_csv(os.path.join(d, "bands.csv"), BANDS, bands)
    rng = np.random.default_rng(1)
    n = 300
    x, y, z = rng.uniform(-0.01, 0.01, n), rng.uniform(-0.01, 0.01, n), rng.uniform(0, 0.04, n)
    for tag in tags:
        write_csv(os.path.join(d, f"grains_{tag}.csv"),
                  "id,x,y,z,eps_s,eps_v,effective_strain,rotation_deg,in_band,boundary,porosity,section_u,section_d".split(","),
                  [[i, x[i], y[i], z[i], rng.uniform(0, 0.05), 0, 0, rng.uniform(0, 3), 0, 0, rng.uniform(0.3, 0.4), x[i],
                    y[i] / 10] for i in range(n)])
        write_csv(os.path.join(d, f"profiles_{tag}.csv"),
                  "band,distance,distance_d50,count,eps_s,eps_v,effective_strain,rotation_deg".split(","),
                  [[1, k * D50 / 2, k / 2, 10, 0.05 / (1 + k * k), 0, 0, 2 / (1 + k * k)] for k in range(-6, 7)
                   if kind[tag] != "none"])
        write_csv(os.path.join(d, f"rose_{tag}.csv"),
                  "region,cos_theta_lo,cos_theta_hi,theta_deg,phi_deg,count,force_sum,count_density,force_density".split(","),
                  [[r, c / 4, (c + 1) / 4, 30 + 15 * c, 45 + 90 * p, 5, 1, 1e6, 1e7] for r in ("band", "outside")
                   for c in range(4) for p in range(4)])
        write_csv(os.path.join(d, f"strong_section_{tag}.csv"), "ua,za,ub,zb,force,in_band".split(","),
                  [[0, 0.01, 0.002, 0.012, 1.5, 1], [0.004, 0.02, 0.005, 0.022, 2, 0]])
        # eps_s: 30 grains in the band at 0.03-0.04, 70 outside at 0-0.01; rotations likewise in degrees.
        write_csv(os.path.join(d, f"histograms_{tag}.csv"),
                  "field,bin_lo,bin_hi,inside,outside,inside_fraction,outside_fraction".split(","),
                  [[f, k * w, (k + 1) * w, 30 * (k == 3), 70 * (k == 0), float(k == 3), float(k == 0)]
                   for f, w in (("eps_s", 0.01), ("rotation_deg", 1.0)) for k in range(4)])
    # sigma_1 tilts in the band (5 deg from vertical) and not outside; before the first band the
    # peak's band stands in.
    rows = []
    for i, tag in enumerate(tags):
        f, t = tag.split("_")
        rows += [stress_row(f, t, "specimen", 3e5, 1e5, 1), stress_row(f, t, "band", 2.5e5, 1e5, 5, "peak" if i == 0 else "own"),
                 stress_row(f, t, "outside", 3.2e5, 1e5, 1)]
    write_csv(os.path.join(d, "stress.csv"), STRESS, rows)
    write_csv(os.path.join(d, "porosity.csv"), "frame,axial_strain,sphere,x,y,z,radius,porosity,n_grains".split(","),
              [[f, e, s, 0, 0, 0.01 * s, 0.004, 0.38 + e, 40] for f, e in (("100", 0.03), ("200", 0.04), ("300", 0.05))
               for s in (1, 2, 3)])
    with open(os.path.join(d, "macroscopic.json"), "w") as f:
        json.dump({"input": "frames" if unit else "tables", "length_unit": unit, "mohr_coulomb_band_deg": 60.0,
                   "roscoe_band_deg": 50.0, "arthur_band_deg": 55.0}, f)


def band_rows_kind(bands, tag):
    return next(b["kind"] for b in bands if f"{b['from']}_{b['to']}" == tag)


def texts(fig):
    """Every title, axis label (colour bars included) and legend entry of fig."""
    out = [fig._suptitle.get_text()] if fig._suptitle else []
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        if ax.get_legend():
            out += [t.get_text() for t in ax.get_legend().get_texts()]
    return [t for t in out if t]


def colourbar_labels(fig):
    return [c.colorbar.ax.get_ylabel() for ax in fig.axes for c in ax.collections if getattr(c, "colorbar", None)]


class Sections(unittest.TestCase):
    """The PFC3D study's section maps of a known field: grains on a 1 mm grid in a 20 mm x 40 mm
    cylinder whose effective strain is 1 inside a band z = 20 mm + x (45 deg, dipping along x,
    2 mm thick) and 0 outside; eps_s is 1 inside a horizontal band at z = 10 mm."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="grainlab_sections_")
        cls.d = os.path.join(cls.tmp, "analysis")
        g = np.arange(-9.5, 10, 1.0) * 1e-3
        gz = np.arange(0.5, 40, 1.0) * 1e-3
        X, Y, Z = (a.ravel() for a in np.meshgrid(g, g, gz, indexing="ij"))
        keep = np.hypot(X, Y) < 0.01
        cls.x, cls.y, cls.z = X[keep], Y[keep], Z[keep]
        eff = (np.abs(cls.z - 0.02 - cls.x) < 0.001 * math.sqrt(2)).astype(float)
        eps = (np.abs(cls.z - 0.01) < 0.001).astype(float)
        make_folder(cls.d, [band_row("0", "1", "single", 45, 0.0, 0.05)], ["0_1"])
        write_csv(os.path.join(cls.d, "grains_0_1.csv"),
                  "id,x,y,z,eps_s,eps_v,effective_strain,rotation_deg,in_band,boundary,porosity,section_u,section_d".split(","),
                  [[i, cls.x[i], cls.y[i], cls.z[i], eps[i], 0, eff[i], 0, 0, 0, 0.3, 0, 0] for i in range(len(cls.x))])
        bands = pa.read_csv(os.path.join(cls.d, "bands.csv"))
        cls.fig = pa.sections(cls.d, "0_1", bands)

    @classmethod
    def tearDownClass(cls):
        plt.close("all")
        shutil.rmtree(cls.tmp)

    def panel(self, row, col):
        """(u, v) in mm and the values in % of one panel's scatter."""
        axes = [ax for ax in self.fig.axes if ax.collections and ax.get_title()]
        ax = axes[row * 7 + col]
        c = ax.collections[0]
        return c.get_offsets().data, np.asarray(c.get_array()), ax.get_title()

    def test_colour_scale_ignores_the_boundary_grains(self):
        # The outermost grains made boundary grains with strains of 5,000 %, and those within
        # 2 D50 of the outermost 3,000 %: the scale stays that of the core (the band's 100 %).
        d = os.path.join(self.tmp, "boundary")
        make_folder(d, [band_row("0", "1", "single", 45, 0.0, 0.05)], ["0_1"])
        eff = (np.abs(self.z - 0.02 - self.x) < 0.001 * math.sqrt(2)).astype(float)
        rad = np.hypot(self.x, self.y)
        edge, skin = rad > 0.009, rad > np.max(rad) - 0.0039
        hot = np.where(edge, 50.0, np.where(skin, 30.0, 0.0))
        write_csv(os.path.join(d, "grains_0_1.csv"),
                  "id,x,y,z,eps_s,eps_v,effective_strain,rotation_deg,in_band,boundary,porosity,section_u,section_d".split(","),
                  [[i, self.x[i], self.y[i], self.z[i], hot[i], 0, hot[i] if skin[i] else eff[i], 0, 0,
                    int(edge[i]), 0.3, 0, 0] for i in range(len(self.x))])
        fig = pa.sections(d, "0_1", pa.read_csv(os.path.join(d, "bands.csv")))
        axes = [ax for ax in fig.axes if ax.collections and ax.get_title()]
        self.assertAlmostEqual(axes[7].collections[0].get_clim()[1], 100.0)  # effective strain: the band's
        self.assertAlmostEqual(axes[0].collections[0].get_clim()[1], 1.0, delta=1e-9)  # eps_s: 0 inside, scale floor
        plt.close(fig)

    def test_vertical_section_along_x_shows_the_band_as_its_trace(self):
        uv, v, t = self.panel(1, 0)
        self.assertIn("along x", t)
        hot = uv[v > 50]
        self.assertGreater(len(hot), 10)
        np.testing.assert_allclose(hot[:, 1], 20 + hot[:, 0], atol=1.5)  # z = 20 mm + x
        self.assertTrue(np.all(v[np.abs(uv[:, 1] - 20 - uv[:, 0]) > 2] < 1))

    def test_vertical_section_along_y_shows_the_band_flat_at_its_height(self):
        uv, v, t = self.panel(1, 1)
        self.assertIn("along y", t)
        hot = uv[v > 50]
        self.assertGreater(len(hot), 10)
        np.testing.assert_allclose(hot[:, 1], 20, atol=1.5)  # x = 0 there: z = 20 mm
        self.assertGreater(np.ptp(hot[:, 0]), 15)  # across the whole width

    def test_transverse_sections_cross_the_band_where_it_passes(self):
        for k, h in enumerate(pa.SECTION_HEIGHTS):
            uv, v, t = self.panel(1, 2 + k)
            zh = 0.5 + h * 39  # the grains span 0.5-39.5 mm
            self.assertIn(f"{zh:.4g}", t)
            hot = uv[v > 50]
            if abs(zh - 20) > 9:  # the band meets the wall there
                continue
            self.assertGreater(len(hot), 3, h)
            # x = z - 20 mm, within the slab (1 mm each side) and the band (1.4 mm)
            np.testing.assert_allclose(hot[:, 0], zh - 20, atol=2.5, err_msg=str(h))
            self.assertAlmostEqual(np.mean(hot[:, 0]), zh - 20, delta=0.6)

    def test_first_row_is_eps_s(self):
        uv, v, _ = self.panel(0, 0)
        np.testing.assert_allclose(uv[v > 50][:, 1], 10, atol=1.01)
        labels = colourbar_labels(self.fig)
        self.assertIn("varepsilon_s", labels[0])
        self.assertIn("gamma_e", labels[1])


class Pfc3dStudy(unittest.TestCase):
    """plot_pfc3d_study.py: the deviator against the cell pressure, its peak, the figures."""

    def test_peak_deviator_and_figures(self):
        tmp = tempfile.mkdtemp(prefix="grainlab_pfc3d_")
        self.addCleanup(shutil.rmtree, tmp)
        cols = ["step", "stage", "axial_strain", "volumetric_strain", "sigma_axial", "stress_ratio_cell", "max_overlap",
                "grains_outside"]
        rows = [[0, "isotropic", 0, 0, 2.1e5, 1.05, 1e-4, 0]]
        for k in range(1, 151):  # deviator 1 MPa x e/0.07 up to 7 %, then 0.8 MPa; a grain out every 10 steps
            e = k / 1000
            q = 1e6 * e / 0.07 if e <= 0.07 else 0.8e6
            rows.append([k, "shear", e, -0.1 * e, 2e5 + q, (2e5 + q) / 2e5, 1e-4 + 1e-6 * k, k // 10])
        runs = {}
        for m in "ab":
            runs[m] = os.path.join(tmp, m)
            os.makedirs(runs[m])
            write_csv(os.path.join(runs[m], "history.csv"), cols, rows)
            write_csv(os.path.join(runs[m], "porosity.csv"), "frame,axial_strain,sphere,x,y,z,radius,porosity,n_grains".split(","),
                      [[f, f / 100, s, 0, 0, 0, 1, 0.26 + f / 100, 70] for f in range(3) for s in range(1, 10)])
        write_csv(os.path.join(runs["b"], "lost.csv"), "step,time,id,x,y,z,vx,vy,vz,size".split(","),
                  [[s, 0, 100 + s, 0.2, 0, 0, 1, 0, 0, 1e-3] for s in (40, 40, 120)])
        sm = ps.summary(runs["a"])
        self.assertAlmostEqual(sm["cell_pressure_pa"], 2e5)
        self.assertAlmostEqual(sm["peak_deviator_pa"], 1e6)
        self.assertAlmostEqual(sm["axial_strain_at_peak"], 0.07)
        self.assertAlmostEqual(sm["volumetric_strain_end"], -0.015)
        self.assertEqual(sm["grains_outside_end"], 15)
        self.assertEqual(sm["lost_end"], 0)  # no lost.csv
        self.assertAlmostEqual(sm["max_overlap_m"], 2.5e-4)
        self.assertEqual(ps.summary(runs["b"])["lost_end"], 3)
        ea, outside, lost, _ = ps.escapes(runs["b"])
        self.assertEqual(lost[ea.index(0.039)], 0)
        self.assertEqual(lost[ea.index(0.04)], 2)  # (removed at step 40: counted from that row)
        self.assertEqual(lost[-1], 3)
        self.assertEqual(len(ps.membrane(runs).axes[0].lines), 4)
        fig = ps.response(runs)
        line = fig.axes[0].lines[0]
        self.assertAlmostEqual(max(line.get_ydata()), 1.0)  # MPa
        self.assertAlmostEqual(max(line.get_xdata()), 15.0)  # %
        self.assertEqual(len(ps.porosity(runs["a"], "a").axes[0].lines), 9)
        plt.close("all")

    def test_sections_at_the_studys_stages(self):
        tmp = tempfile.mkdtemp(prefix="grainlab_pfc3d_stages_")
        self.addCleanup(shutil.rmtree, tmp)
        ana = os.path.join(tmp, "cumulative")
        bands = [band_row("0", str(k), "single", 45, 0.0, k * 0.011) for k in range(1, 14)]
        make_folder(ana, bands, [f"0_{k}" for k in range(1, 14)])
        _, tags = ps.stage_tags(ana)
        self.assertEqual(tags, [(0.055, "0_5"), (0.088, "0_8")])  # 5.5 % and 8.8 %: the 5th and 8th
        names = ps.stage_sections(ana, "a", tmp)
        self.assertEqual(names, ["sections_a_5.5.png", "sections_a_8.8.png"])
        for n in names:
            self.assertGreater(os.path.getsize(os.path.join(tmp, n)), 10000)
        plt.close("all")


class Plots(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="grainlab_plots_")
        # A run: strains 3-4 %, 4-5 % (no band) and 5-6 % (an X: two rows).
        cls.run_dir = os.path.join(cls.tmp, "run", "analysis")
        cls.tags = ["100_200", "200_300", "300_400"]
        cls.bands = [band_row("100", "200", "single", 55, 0.03, 0.04), band_row("200", "300", "none", None, 0.04, 0.05),
                     band_row("300", "400", "x", 58, 0.05, 0.06), band_row("300", "400", "x", 62, 0.05, 0.06)]
        make_folder(cls.run_dir, cls.bands, cls.tags)
        # Grain tables: no strains, no frames, lengths in an unknown unit.
        cls.scan = os.path.join(cls.tmp, "scan")
        make_folder(cls.scan, [band_row("scan0", "scan1", "single", 50, "", "")], ["scan0_scan1"], unit=None)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def figures(self, d, tag):
        bands = pa.read_csv(os.path.join(d, "bands.csv"))
        figs = {name: getattr(pa, name)(d, tag, bands) for name in ("section", "sections", "profiles", "rose", "strong")}
        figs["histograms"] = pa.histograms(d, tag, bands)
        figs["inclination"] = pa.inclination(d, bands)
        figs["orientation"] = pa.orientation(d, bands)
        figs["regions"] = pa.regions(d, bands)
        figs["porosity"] = pa.porosity(d)
        for name, fig in figs.items():
            if not (name == "profiles" and band_rows_kind(bands, tag) == "none"):  # no band, no profile
                self.assertIsNotNone(fig, name)
        self.addCleanup(plt.close, "all")
        return {name: fig for name, fig in figs.items() if fig is not None}

    def test_run_titles_give_strain_ranges_in_percent(self):
        for tag, rng in zip(self.tags, ("3.0–4.0 %", "4.0–5.0 %", "5.0–6.0 %")):
            for name, fig in self.figures(self.run_dir, tag).items():
                if name in ("inclination", "orientation", "regions", "porosity"):
                    continue
                title = " ".join(texts(fig)[:1] + [ax.get_title() for ax in fig.axes])
                self.assertIn(f"axial strain {rng}", title, name)
                self.assertNotRegex(title, r"increment \d+_\d+:", name)  # not the bare step numbers
            plt.close("all")

    def test_run_lengths_in_mm_strains_in_percent(self):
        figs = self.figures(self.run_dir, "100_200")
        for name, fig in figs.items():
            for t in texts(fig) + colourbar_labels(fig):
                self.assertNotIn("[length]", t, name)
        for name in ("section", "sections", "strong"):
            for ax in figs[name].axes:
                if ax.get_xlabel():
                    self.assertIn("[mm]", ax.get_xlabel(), name)
                    self.assertIn("[mm]", ax.get_ylabel(), name)
        # The data are converted, not only the labels: grains span +-0.01 m = +-10 mm, z up to 40 mm.
        u = figs["section"].axes[0].collections[0].get_offsets()
        self.assertGreater(np.max(np.abs(u[:, 0])), 5)
        self.assertLess(np.max(np.abs(u[:, 0])), 10.001)
        self.assertGreater(np.max(u[:, 1]), 30)
        line = figs["strong"].axes[0].lines[0]
        np.testing.assert_allclose(line.get_xdata(), [0, 2])
        np.testing.assert_allclose(line.get_ydata(), [10, 12])
        # eps_s up to 0.05 is shown as up to 5 %.
        self.assertGreater(np.nanmax(figs["section"].axes[0].collections[0].get_array()), 1)
        self.assertAlmostEqual(np.nanmax(figs["profiles"].axes[0].lines[0].get_ydata()), 5)
        self.assertIn("[%]", figs["profiles"].axes[0].get_ylabel())

    def test_colour_bars_have_units(self):
        figs = self.figures(self.run_dir, "100_200")
        labels = colourbar_labels(figs["section"]) + colourbar_labels(figs["sections"])
        self.assertEqual(len(labels), 5)  # eps_s, rotation, porosity; eps_s, effective strain
        for label in labels:
            self.assertRegex(label, r"\[(%|deg|-)\]$")
        self.assertIn("[%]", labels[0])
        self.assertIn("[%]", labels[-1])
        self.assertIn("sr", figs["rose"].axes[0].get_title())  # force density per volume and solid angle

    def test_inclination_in_percent_and_keeps_none(self):
        fig = self.figures(self.run_dir, "100_200")["inclination"]
        ax = fig.axes[0]
        self.assertIn("[%]", ax.get_xlabel())
        lines = {l.get_label(): l for l in ax.lines}
        np.testing.assert_allclose(lines["single"].get_xdata(), [4])
        np.testing.assert_allclose(lines["x"].get_xdata(), [6, 6])
        self.assertIn("no band", lines)
        np.testing.assert_allclose(lines["no band"].get_xdata(), [5])
        self.assertTrue(np.all(np.isfinite(lines["no band"].get_ydata())))
        self.assertIn("no band", [t.get_text() for t in ax.get_legend().get_texts()])

    def test_inclination_has_the_band_volume_angles(self):
        lines = {l.get_label(): l for l in self.figures(self.run_dir, "100_200")["inclination"].axes[0].lines}
        for name, y in (("Mohr-Coulomb, band volume", 62), ("Roscoe, band volume", 52)):
            np.testing.assert_allclose(lines[name].get_xdata(), [4, 5, 6])  # one per increment
            np.testing.assert_allclose(lines[name].get_ydata(), [y] * 3)

    def test_histograms_inside_and_outside_in_percent(self):
        fig = self.figures(self.run_dir, "100_200")["histograms"]
        a, b = fig.axes
        self.assertIn("[%]", a.get_xlabel())
        self.assertIn("[deg]", b.get_xlabel())
        legend = [t.get_text() for t in a.get_legend().get_texts()]
        self.assertIn("in the band: 30 grains", legend[0])
        self.assertIn("mean ≈ 3.5", legend[0])  # the bin 3-4 %: strains are shown in %
        self.assertIn("outside: 70 grains", legend[1])
        edges = a.patches[0].get_data().edges
        np.testing.assert_allclose(edges, [0, 1, 2, 3, 4])

    def test_orientation_against_the_platen(self):
        fig = self.figures(self.run_dir, "100_200")["orientation"]
        band, platen = fig.axes[0].lines
        np.testing.assert_allclose(band.get_xdata(), [4, 5, 6, 6])
        np.testing.assert_allclose(band.get_ydata()[[0, 2, 3]], [0, 0, 0])
        self.assertTrue(np.isnan(band.get_ydata()[1]))  # no band, no orientation
        np.testing.assert_allclose(platen.get_ydata(), [20] * 4)
        self.assertIn("[%]", fig.axes[0].get_xlabel())

    def test_regions_sigma1_from_horizontal_and_stress_ratio(self):
        a, b = self.figures(self.run_dir, "100_200")["regions"].axes
        la = {l.get_label(): l for l in a.lines}
        np.testing.assert_allclose(la["band volume"].get_ydata(), [85] * 3)
        np.testing.assert_allclose(la["outside"].get_ydata(), [89] * 3)
        np.testing.assert_allclose(la["band volume"].get_xdata(), [4, 5, 6])
        lb = {l.get_label(): l for l in b.lines}
        np.testing.assert_allclose(lb["band volume"].get_ydata(), [2.5] * 3)
        np.testing.assert_allclose(lb["specimen"].get_ydata(), [3] * 3)
        self.assertIn("the peak's band volume (before the peak)", la)  # the first increment's band is the peak's
        self.assertIn("from horizontal [deg]", a.get_ylabel())

    def test_porosity_legend_has_unit(self):
        ax = self.figures(self.run_dir, "100_200")["porosity"].axes[0]
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        self.assertEqual(len(legend), 3)
        for t, z in zip(legend, ("10", "20", "30")):
            self.assertIn(f"z = {z} mm", t)
        self.assertIn("[%]", ax.get_xlabel())
        self.assertIn("[-]", ax.get_ylabel())
        np.testing.assert_allclose(ax.lines[0].get_xdata(), [3, 4, 5])

    def test_tables_length_unit_is_the_inputs(self):
        figs = self.figures(self.scan, "scan0_scan1")
        for name, fig in figs.items():
            for t in texts(fig) + colourbar_labels(fig):
                self.assertNotIn("[length]", t, name)
                self.assertNotRegex(t, r"\bmm\b", name)  # the unit of a table is not known
        self.assertIn("[input length unit]", figs["section"].axes[0].get_xlabel())
        self.assertIn("input length unit", " ".join(texts(figs["porosity"])))
        self.assertIn("axial strain n/a", figs["section"]._suptitle.get_text())
        # Lengths are left as they are.
        self.assertLess(np.max(np.abs(figs["section"].axes[0].collections[0].get_offsets()[:, 0])), 0.011)

    def test_length_unit_from_macroscopic_json(self):
        # A run without strains (not triaxial) is still in metres: analyze records what it read.
        out = os.path.join(self.tmp, "settle", "analysis")
        make_folder(out, [band_row("0", "2000", "none", None, "", "")], ["0_2000"])
        self.assertEqual(pa.length_unit(out), ("mm", 1e3))
        self.assertEqual(pa.length_unit(self.scan), ("input length unit", 1.0))
        os.remove(os.path.join(out, "macroscopic.json"))  # unknown: left as it is
        self.assertEqual(pa.length_unit(out), ("input length unit", 1.0))

    def test_band_table_one_row_per_band(self):
        rows = bt.table(self.run_dir).splitlines()
        self.assertEqual(len(rows), 2 + len(self.bands))
        first = [c.strip() for c in rows[2].strip("|").split("|")]
        self.assertEqual(first[:3], ["3.0–4.0", "single", "55.0"])
        self.assertEqual(first[3:5], ["62.0 (peak's band)", "52.0 (peak's band)"])  # the first increment uses the peak's
        self.assertEqual(first[5:8], ["0.0", "20.0", "20.0"])  # orientation, platen motion, their difference
        self.assertEqual(first[-1], "2.50 / 3.20")  # sigma_1 / sigma_3 in the band and outside
        none = [c.strip() for c in rows[3].strip("|").split("|")]
        self.assertEqual(none[1:3], ["none", "–"])

    def test_main_writes_pngs(self):
        argv = sys.argv
        sys.argv = ["plot_analysis.py", self.run_dir, "all"]
        try:
            pa.main()
        finally:
            sys.argv = argv
        for name in ("section", "sections", "profiles", "rose", "strong", "histograms"):
            for tag in self.tags:
                made = os.path.exists(os.path.join(self.run_dir, f"{name}_{tag}.png"))
                self.assertEqual(made, not (name == "profiles" and tag == "200_300"), (name, tag))
        for name in ("inclination", "orientation", "regions", "porosity"):
            self.assertTrue(os.path.exists(os.path.join(self.run_dir, f"{name}.png")))


if __name__ == "__main__":
    unittest.main()
