#!/usr/bin/python3
"""End-to-end tests of the grainlab command: outputs read back by VTK's own reader, export,
interruption and restart, blow-up handling, check, error exits. Usage: test_cli.py GRAINLAB"""
import csv
import glob
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import math
import warnings
import xml.etree.ElementTree as ET

import numpy
import pandas
import vtk
from vtk.util.numpy_support import vtk_to_numpy

GRAINLAB = os.path.abspath(sys.argv.pop(1)) if len(sys.argv) > 1 else "grainlab"
# GRAINLAB_TEST_QUICK=1 skips the full triaxial runs (CI's sanitizer pass, ~10x slower).
QUICK = os.environ.get("GRAINLAB_TEST_QUICK") == "1"

SMALL = """
[simulation]
steps = 6000
dt = 5e-6
seed = 4
[output]
history_every = 500
frame_every = 2000
checkpoint_every = 3000
[[material]]
name = "glass"
density = 2500
youngs_modulus = 5e7
restitution = 0.5
friction = 0.5
[[wall]]
name = "floor"
type = "plane"
normal = [0, 0, 1]
material = "glass"
[[wall]]
name = "tube"
type = "cylinder"
radius = 0.01
length = 0.05
material = "glass"
[[generate]]
count = 400
material = "glass"
radius_range = [0.0008, 0.0012]
region = "cylinder"
base_center = [0, 0, 0]
cylinder_radius = 0.0098
height = 0.03
velocity = [0, 0, -1]
"""


# Commands run in a scratch folder unless told otherwise: defaults such as analyze's
# ./analysis must not land in the source tree.
SCRATCH = tempfile.mkdtemp(prefix="grainlab_cwd_")


def run(*args, **kw):
    kw.setdefault("cwd", SCRATCH)
    return subprocess.run([GRAINLAB, *args], capture_output=True, text=True, **kw)


def assert_tables_load(test, files):
    """Every CSV loads with numpy.genfromtxt(names=True, delimiter=",") and pandas.read_csv with
    no other options (no warnings either), to the same columns and rows."""
    test.assertTrue(files)
    for f in files:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            a = numpy.atleast_1d(numpy.genfromtxt(f, names=True, delimiter=","))
            d = pandas.read_csv(f)
        test.assertEqual(len(a.dtype.names), len(d.columns), f)
        test.assertEqual(len(a), len(d), f)
        test.assertFalse([c for c in d.columns if str(c).startswith("Unnamed")], f)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def read_csv(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    return list(csv.DictReader(lines))


class Cli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="grainlab_cli_")
        cls.scenario = os.path.join(cls.tmp, "small.toml")
        with open(cls.scenario, "w") as f:
            f.write(SMALL)
        cls.out = os.path.join(cls.tmp, "out")
        r = run("run", cls.scenario, "-o", cls.out, "-j", "2")
        assert r.returncode == 0, r.stderr

    @unittest.skipIf(QUICK, "GRAINLAB_TEST_QUICK")
    def test_builtin_default_runs_threaded(self):
        # The main job (a triaxial test of 4,000 spheres), sheared to 1 % only, 2 threads.
        out = os.path.join(self.tmp, "default")
        r = run("run", "-o", out, "-j", "2", "--set", "triaxial.target_axial_strain=0.01")
        self.assertEqual(r.returncode, 0, r.stderr)
        # The progress line is in the test's terms and ends at 100 % with the end of shearing.
        lines = [l for l in r.stderr.splitlines() if l.startswith("triaxial ")]
        self.assertTrue(lines, r.stderr)
        self.assertIn("triaxial done: axial strain", lines[-1])
        self.assertIn("/ 0.01, 100.0 %", lines[-1])
        self.assertIn("ETA 00:00:00", lines[-1])
        # Kinetic energy and touching contacts of the last diagnostics.
        self.assertRegex(lines[-1], r"  KE [0-9.e+-]+ J  [0-9]{4,} contacts  ")
        info = read_json(os.path.join(out, "run.json"))
        self.assertEqual(info["particles"], 4000)
        self.assertEqual(info["status"], "completed")
        rows = read_csv(os.path.join(out, "history.csv"))
        self.assertEqual(rows[-1]["stage"], "done")
        self.assertGreater(float(rows[-1]["stress_ratio"]), 1.5)
        self.assertTrue(os.path.exists(os.path.join(out, "triaxial.png")))

    def test_level_set_grains_output(self):
        toml = """
[simulation]
steps = 400
dt = 2e-5
[output]
frame_every = 200
[[template]]
name = "egg"
kind = "ellipsoid"
semi_axes = [0.003, 0.002, 0.0015]
surface_nodes = 300
[[material]]
name = "m"
density = 2500
youngs_modulus = 1e6
[[wall]]
type = "plane"
normal = [0, 0, 1]
material = "m"
"""
        for k in range(3):
            toml += '[[particle]]\nmaterial = "m"\ntemplate = "egg"\nposition = [%g, 0, 0.004]\n' \
                    'orientation = [0.9, 0.1, %g, 0.2]\n' % (0.007 * k, 0.1 * k)
        path = os.path.join(self.tmp, "grains.toml")
        with open(path, "w") as f:
            f.write(toml)
        out = os.path.join(self.tmp, "grains")
        r = run("run", path, "-o", out, "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        files = [d.get("file") for d in ET.parse(os.path.join(out, "surfaces.pvd")).getroot().iter("DataSet")]
        self.assertEqual(len(files), 3)
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(out, files[-1]))
        reader.Update()
        self.assertEqual(reader.GetOutput().GetNumberOfPoints(), 3 * 300)
        r = run("export", out, "--orientation")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = r.stdout.splitlines()
        self.assertEqual(lines[0], "id,x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],wx [rad/s],wy [rad/s],wz [rad/s],"
                                   "radius [m],qw,qx,qy,qz,equivalent_radius [m]")
        for line in lines[1:]:
            v = [float(t) for t in line.split(",")]
            self.assertAlmostEqual(sum(c * c for c in v[11:15]), 1.0, places=12)
            self.assertAlmostEqual(v[15], (0.003 * 0.002 * 0.0015) ** (1 / 3), delta=2e-5)
            self.assertGreater(v[10], v[15])  # bounding radius > equivalent radius

    def test_version(self):
        r = run("--version")
        self.assertEqual(r.returncode, 0)
        self.assertTrue(r.stdout.startswith("grainlab "))

    def test_run_json(self):
        info = read_json(os.path.join(self.out, "run.json"))
        for key in ("version", "configuration", "seed", "threads", "wall_time", "particle_steps_per_second", "dt"):
            self.assertIn(key, info)
        self.assertEqual(info["status"], "completed")
        self.assertEqual(info["threads"], 2)
        self.assertEqual(info["configuration"]["simulation"]["steps"], 6000)

    def test_history_columns(self):
        rows = read_csv(os.path.join(self.out, "history.csv"))
        for col in ("step", "time", "kinetic_energy", "rotational_energy", "n_contacts", "max_overlap",
                    "floor_fz", "tube_fx", "tube_tz"):
            self.assertIn(col, rows[0])
        self.assertEqual([int(r["step"]) for r in rows], list(range(0, 6001, 500)))
        self.assertGreater(int(rows[-1]["n_contacts"]), 100)

    def test_tables_load_without_options(self):
        # history.csv, its units sidecar (named in run.json) and an export load in numpy and
        # pandas as they are; the export's names carry units.
        exported = os.path.join(self.tmp, "exported.csv")
        r = run("export", self.out, "-o", exported)
        self.assertEqual(r.returncode, 0, r.stderr)
        files = glob.glob(os.path.join(self.out, "**", "*.csv"), recursive=True)
        self.assertIn(os.path.join(self.out, "history.csv"), files)
        assert_tables_load(self, files + [exported])
        info = read_json(os.path.join(self.out, "run.json"))
        self.assertEqual(info["history"], {"file": "history.csv", "units": "history_units.csv"})
        units = pandas.read_csv(os.path.join(self.out, info["history"]["units"]))
        history = pandas.read_csv(os.path.join(self.out, "history.csv"))
        self.assertEqual(list(units["column"]), list(history.columns))
        unit = dict(zip(units["column"], units["unit"]))
        self.assertEqual((unit["time"], unit["max_overlap"], unit["floor_fz"], unit["tube_tz"]), ("s", "m", "N", "N m"))
        self.assertEqual(list(history["step"]), list(range(0, 6001, 500)))
        self.assertIn("x [m]", pandas.read_csv(exported).columns)
        self.assertIn("vx_ms", numpy.genfromtxt(exported, names=True, delimiter=",").dtype.names)

    def test_frames_read_by_vtk(self):
        pvd = ET.parse(os.path.join(self.out, "frames.pvd")).getroot()
        files = [d.get("file") for d in pvd.iter("DataSet")]
        self.assertEqual(len(files), 4)  # steps 0, 2000, 4000, 6000
        for f in files:
            reader = vtk.vtkXMLUnstructuredGridReader()
            reader.SetFileName(os.path.join(self.out, f))
            reader.Update()
            grid = reader.GetOutput()
            self.assertEqual(grid.GetNumberOfPoints(), 400)
            pd = grid.GetPointData()
            for name, comps in (("id", 1), ("radius", 1), ("velocity", 3), ("angular_velocity", 3), ("orientation", 4)):
                arr = pd.GetArray(name)
                self.assertIsNotNone(arr, name)
                self.assertEqual(arr.GetNumberOfComponents(), comps)
            r = vtk_to_numpy(pd.GetArray("radius"))
            self.assertTrue(((r >= 0.0008) & (r <= 0.0012)).all())
        cpvd = ET.parse(os.path.join(self.out, "contacts.pvd")).getroot()
        last = [d.get("file") for d in cpvd.iter("DataSet")][-1]
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(self.out, last))
        reader.Update()
        grid = reader.GetOutput()
        self.assertGreater(grid.GetNumberOfCells(), 100)
        self.assertEqual(grid.GetCellData().GetArray("force").GetNumberOfComponents(), 3)
        fn = vtk_to_numpy(grid.GetCellData().GetArray("normal_force"))
        self.assertTrue((fn >= 0).all())  # repulsive (0 where the dashpot clamp holds)
        self.assertTrue((fn > 0).any())

    def test_export_csv_matches_frame(self):
        r = run("export", self.out, "--frame", "last", "--format", "csv")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = r.stdout.splitlines()
        self.assertEqual(lines[0], "id,x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],wx [rad/s],wy [rad/s],wz [rad/s],"
                                   "radius [m]")
        self.assertEqual(len(lines), 401)
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(self.out, "frames", "particles_000000006000.vtu"))
        reader.Update()
        pts = vtk_to_numpy(reader.GetOutput().GetPoints().GetData())
        first = [float(v) for v in lines[1].split(",")]
        self.assertEqual(first[1:4], list(pts[0]))  # full round-trip precision
        r = run("export", self.out, "--frame", "2000", "--format", "vtu", "-o", os.path.join(self.tmp, "e.vtu"))
        self.assertEqual(r.returncode, 0, r.stderr)
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(self.tmp, "e.vtu"))
        reader.Update()
        self.assertEqual(reader.GetOutput().GetNumberOfPoints(), 400)
        r = run("export", self.out, "--frame", "7", "--format", "csv")
        self.assertEqual(r.returncode, 2)
        self.assertIn("no frame at that step", r.stderr)

    def test_checkpoints_written(self):
        ck = sorted(os.listdir(os.path.join(self.out, "checkpoints")))
        self.assertEqual(ck, ["step_000000000000.ckpt", "step_000000003000.ckpt", "step_000000006000.ckpt"])

    def test_restart_continues_bitwise(self):
        # Restart at 3000 into a new folder and compare the final frame with the straight run.
        out2 = os.path.join(self.tmp, "restarted")
        ck = os.path.join(self.out, "checkpoints", "step_000000003000.ckpt")
        r = run("run", "--restart", ck, "-o", out2, "-j", "1", "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        a = run("export", self.out, "--frame", "6000").stdout
        b = run("export", out2, "--frame", "6000").stdout
        self.assertEqual(a, b)
        rows = read_csv(os.path.join(out2, "history.csv"))
        self.assertEqual(int(rows[0]["step"]), 3500)

    def test_interrupt_writes_checkpoint_and_restart_finishes(self):
        out3 = os.path.join(self.tmp, "interrupted")
        p = subprocess.Popen([GRAINLAB, "run", self.scenario, "-o", out3, "-q", "--set", "simulation.steps=2000000",
                              "--set", "output.checkpoint_every=0", "--set", "output.frame_every=0"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(2.0)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
        self.assertEqual(p.returncode, 130, err)
        info = read_json(os.path.join(out3, "run.json"))
        self.assertEqual(info["status"], "interrupted")
        cks = sorted(os.listdir(os.path.join(out3, "checkpoints")))[1:]  # [0] is the one at step 0
        self.assertEqual(len(cks), 1)
        step = int(cks[0][5:17])
        # The message names the checkpoint and the command that continues the run.
        path = os.path.join(out3, "checkpoints", cks[0])
        self.assertIn("checkpoint written to %s; continue with: grainlab run --restart %s" % (path, path), err)
        rows = read_csv(os.path.join(out3, "history.csv"))  # readable, complete rows
        self.assertLessEqual(int(rows[-1]["step"]), step)
        # Without -o a restart continues in the checkpoint's own output folder.
        r = run("run", "--restart", os.path.join(out3, "checkpoints", cks[0]), "-q",
                "--set", "simulation.steps=%d" % (step + 100), cwd=self.tmp)
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = read_csv(os.path.join(out3, "history.csv"))
        steps = [int(r["step"]) for r in rows]
        self.assertEqual(steps, sorted(set(steps)))  # no duplicated rows after the restart
        self.assertEqual(steps[-1], step + 100)

    def test_blow_up_keeps_outputs(self):
        # Far too soft for the impact speed: the overlap passes half a radius.
        toml = SMALL.replace("youngs_modulus = 5e7", "youngs_modulus = 2e3").replace("steps = 6000", "steps = 20000") \
            .replace("velocity = [0, 0, -1]", "velocity = [0, 0, -30]").replace("checkpoint_every = 3000", "checkpoint_every = 10")
        path = os.path.join(self.tmp, "soft.toml")
        with open(path, "w") as f:
            f.write(toml)
        out4 = os.path.join(self.tmp, "blown")
        r = run("run", path, "-o", out4, "-q", "--set", "simulation.dt=2e-5")
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("blew up", r.stderr)
        info = read_json(os.path.join(out4, "run.json"))
        self.assertEqual(info["status"], "blown_up")
        self.assertTrue(os.listdir(os.path.join(out4, "checkpoints")))
        read_csv(os.path.join(out4, "history.csv"))

    def test_check_prints_figures(self):
        r = run("check", self.scenario)
        self.assertEqual(r.returncode, 0, r.stderr)
        for s in ("critical time step", "Rayleigh time step", "total mass", "expected contact time"):
            self.assertIn(s, r.stdout)

    def test_bad_input_exits_2(self):
        path = os.path.join(self.tmp, "bad.toml")
        with open(path, "w") as f:
            f.write(SMALL.replace("friction = 0.5", "friction = 0.5\nfricton = 0.3"))
        r = run("check", path)
        self.assertEqual(r.returncode, 2)
        line = SMALL.replace("friction = 0.5", "friction = 0.5\nfricton = 0.3").splitlines().index("fricton = 0.3") + 1
        self.assertIn("bad.toml:%d:" % line, r.stderr)
        self.assertIn("unknown key 'material[0].fricton'", r.stderr)
        r = run("run", os.path.join(self.tmp, "missing.toml"))
        self.assertEqual(r.returncode, 2)


EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples")


@unittest.skipIf(QUICK, "GRAINLAB_TEST_QUICK")
class Triaxial(unittest.TestCase):
    """The triaxial example: stress-ratio history the same bits on 1 and 2 threads, a restart
    in the middle of shearing continues bitwise, and the columns of issue 4 are there."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="grainlab_triaxial_")
        cls.scenario = os.path.join(EXAMPLES, "triaxial_spheres.toml")
        cls.outs = {}
        for t in (1, 2):
            out = os.path.join(cls.tmp, "j%d" % t)
            r = run("run", cls.scenario, "-o", out, "-q", "-j", str(t), "--set", "output.checkpoint_every=2000",
                    "--set", "output.frame_every=0")
            assert r.returncode == 0, r.stderr
            cls.outs[t] = out

    def test_columns_and_stages(self):
        rows = read_csv(os.path.join(self.outs[1], "history.csv"))
        for col in ("stage", "axial_strain", "volumetric_strain", "sigma_axial", "sigma_radial", "q", "p",
                    "stress_ratio", "platen_tilt", "platen_lateral_x", "platen_lateral_y", "inertial_number"):
            self.assertIn(col, rows[0])
        stages = [r["stage"] for r in rows]
        self.assertEqual(stages[0], "compaction")
        for s in ("isotropic", "shear", "done"):
            self.assertIn(s, stages)
        last = rows[-1]
        self.assertAlmostEqual(float(last["axial_strain"]), 0.1, delta=0.002)
        # Quasi-static shearing of frictional spheres: the stress ratio rises well above 1,
        # the cell pressure holds, the inertial number is below 1e-3.
        shear = [r for r in rows if r["stage"] == "shear"]
        self.assertGreater(max(float(r["stress_ratio"]) for r in shear), 1.8)
        for r in shear:
            self.assertAlmostEqual(float(r["sigma_radial"]) / 1e5, 1.0, delta=0.05)
            self.assertLess(float(r["inertial_number"]), 1e-3)
        info = read_json(os.path.join(self.outs[1], "run.json"))
        self.assertEqual(info["status"], "completed")
        self.assertIn("triaxial test done", info["message"])
        # Wall time and steps per stage: the steps add up, the stages are those of the history.
        stages = info["triaxial_stages"]
        self.assertEqual(sum(s["steps"] for s in stages.values()), info["steps_done"])
        self.assertEqual(set(stages), {"compaction", "isotropic", "shear", "done"})
        self.assertLessEqual(sum(s["wall_time"] for s in stages.values()), info["wall_time"] * 1.001)
        # The engine's share of each stage: its stage times add up to the run's loop time.
        engine_keys = ("integrate_s", "neighbors_s", "pair_forces_s", "wall_forces_s", "scatter_s", "bonds_s")
        for k in engine_keys:
            self.assertAlmostEqual(sum(s["engine"][k] for s in stages.values()), info["stages"][k], delta=1e-6)
        for s in stages.values():
            self.assertGreaterEqual(s["engine"]["outside_step_s"], -1e-6)
        # 10 % at 5 /s with dt = 5 us: 4,000 steps of shearing.
        self.assertAlmostEqual(stages["shear"]["steps"], 0.1 / (5.0 * 5e-6), delta=2)
        with open(os.path.join(self.outs[1], "triaxial.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def test_dense_specimen_peaks_and_dilates(self):
        # Compacted without friction, the specimen is dense: with friction 0.5 between spheres
        # the peak stress ratio lies where DEM studies of dense sphere packings put it
        # (phi_peak ~ 28-36 deg: sigma1/sigma3 = (1 + sin phi) / (1 - sin phi) = 2.8-3.9),
        # reached before 8 % axial strain, and the specimen dilates (negative volumetric strain).
        out = os.path.join(self.tmp, "dense")
        r = run("run", self.scenario, "-o", out, "-q", "-j", "2", "--set", "triaxial.compaction_friction=0",
                "--set", "output.frame_every=0")
        self.assertEqual(r.returncode, 0, r.stderr)
        shear = [r for r in read_csv(os.path.join(out, "history.csv")) if r["stage"] in ("shear", "done")]
        peak = max(shear, key=lambda r: float(r["stress_ratio"]))
        self.assertGreater(float(peak["stress_ratio"]), 2.8)
        self.assertLess(float(peak["stress_ratio"]), 3.9)
        self.assertLess(float(peak["axial_strain"]), 0.08)
        self.assertLess(float(shear[-1]["volumetric_strain"]), -0.005)

    def test_same_bits_on_any_thread_count(self):
        with open(os.path.join(self.outs[1], "history.csv")) as a, open(os.path.join(self.outs[2], "history.csv")) as b:
            self.assertEqual(a.read(), b.read())

    def test_restart_during_shearing_is_bitwise(self):
        rows = read_csv(os.path.join(self.outs[1], "history.csv"))
        first_shear = next(int(r["step"]) for r in rows if r["stage"] == "shear")
        ck = (first_shear // 2000 + 1) * 2000  # the first checkpoint inside the shear stage
        out = os.path.join(self.tmp, "restarted")
        r = run("run", "--restart", os.path.join(self.outs[1], "checkpoints", "step_%012d.ckpt" % ck), "-o", out,
                "-q", "-j", "1")
        self.assertEqual(r.returncode, 0, r.stderr)
        def data(folder):
            with open(os.path.join(folder, "history.csv")) as f:
                return [l for l in f if not l.startswith("#")]
        a, b = data(self.outs[1]), data(out)
        self.assertEqual(a[-1], b[-1])
        self.assertEqual(a[-5:], b[-5:])

    def test_analyze_finds_the_band(self):
        # Frames every 1 % of shearing (frame_every_strain), contacts with points: the analysis
        # of every increment, with the band found once the specimen has peaked, the interior
        # stress at the cell pressure laterally, and the figures and VTU fields written.
        out = self.outs[2]
        frames = sorted(f for f in os.listdir(os.path.join(out, "frames")) if f.startswith("particles_"))
        self.assertGreaterEqual(len(frames), 11, frames)
        dest = os.path.join(self.tmp, "analysis")
        r = run("analyze", out, "-o", dest, "-j", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        bands = read_csv(os.path.join(dest, "bands.csv"))
        for col in ("from", "to", "kind", "inclination_deg", "orientation_deg", "thickness_d50", "n_band_grains",
                    "nx", "ny", "nz", "cx", "cy", "cz"):
            self.assertIn(col, bands[0])
        increments = sorted(set((b["from"], b["to"]) for b in bands))
        self.assertGreaterEqual(len(increments), 9)
        late = [b for b in bands if float(b["axial_strain_from"]) >= 0.05]
        found = [b for b in late if b["kind"] != "none"]
        self.assertGreaterEqual(len(found), len(late) // 2, late)
        for b in found:
            self.assertGreater(float(b["inclination_deg"]), 20)
            self.assertLess(float(b["inclination_deg"]), 90)
            self.assertGreater(float(b["thickness_d50"]), 1)
        stress = read_csv(os.path.join(dest, "stress.csv"))
        history = read_csv(os.path.join(out, "history.csv"))
        for s in (x for x in stress if x["region"] == "specimen"):
            # Interior (Love-Weber) stress against the boundary: lateral at the cell pressure.
            self.assertAlmostEqual(float(s["sxx"]) / 1e5, 1.0, delta=0.15, msg=s)
            self.assertAlmostEqual(float(s["syy"]) / 1e5, 1.0, delta=0.15, msg=s)
            step = int(s["to"])
            row = min(history, key=lambda h: abs(int(h["step"]) - step))
            self.assertAlmostEqual(float(s["szz"]) / float(row["sigma_axial"]), 1.0, delta=0.15, msg=(s, row))
        last = increments[-1]
        tag = "%s_%s" % last
        grains = read_csv(os.path.join(dest, "grains_%s.csv" % tag))
        for col in ("id", "x", "y", "z", "eps_s", "eps_v", "effective_strain", "rotation_deg", "in_band"):
            self.assertIn(col, grains[0])
        self.assertGreater(sum(g["in_band"] != "0" for g in grains), 100)
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(dest, "grains_%s.vtu" % tag))
        reader.Update()
        pd = reader.GetOutput().GetPointData()
        eps = vtk_to_numpy(pd.GetArray("eps_s"))
        self.assertEqual(len(eps), len(grains))
        self.assertEqual(pd.GetArray("rotation_axis").GetNumberOfComponents(), 3)
        for png in ("section_%s.png" % tag, "sections_%s.png" % tag, "profiles_%s.png" % tag, "rose_%s.png" % tag,
                    "strong_%s.png" % tag, "inclination.png", "porosity.png"):
            with open(os.path.join(dest, png), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", png)
        assert_tables_load(self, glob.glob(os.path.join(dest, "*.csv")) + [os.path.join(out, "history.csv")])
        units = pandas.read_csv(os.path.join(out, "history_units.csv"))
        self.assertEqual(dict(zip(units["column"], units["unit"]))["sigma_axial"], "Pa")
        macro = read_json(os.path.join(dest, "macroscopic.json"))
        self.assertGreater(macro["friction_angle_deg"], 20)
        self.assertAlmostEqual(macro["mohr_coulomb_band_deg"], 45 + macro["friction_angle_deg"] / 2, places=6)
        # By axial strain: the frames nearest to 4 % and 6 %.
        r = run("analyze", out, "--strains", "0.04", "0.06", "-o", os.path.join(self.tmp, "by_strain"), "--figures", "none")
        self.assertEqual(r.returncode, 0, r.stderr)
        b = read_csv(os.path.join(self.tmp, "by_strain", "bands.csv"))[0]
        self.assertAlmostEqual(float(b["axial_strain_from"]), 0.04, delta=0.003)
        self.assertAlmostEqual(float(b["axial_strain_to"]), 0.06, delta=0.003)
        # The LS-DEM study's measures: a band volume of 10 D50, a slice of all contact forces,
        # histograms inside and outside, the band-volume angles and the band's confidence.
        study = os.path.join(self.tmp, "study")
        r = run("analyze", out, "--strains", "0.04", "0.06", "-o", study, "--figures", "none", "--band-thickness", "10",
                "--slice-thickness", "1.4e-3")
        self.assertEqual(r.returncode, 0, r.stderr)
        b = read_csv(os.path.join(study, "bands.csv"))[0]
        for col in ("explained", "contrast", "core_share", "platen_dx", "platen_dy", "platen_azimuth_deg",
                    "orientation_from_platen_deg"):
            self.assertIn(col, b)
        if b["orientation_from_platen_deg"]:
            self.assertGreaterEqual(float(b["orientation_from_platen_deg"]), 0)
            self.assertLessEqual(float(b["orientation_from_platen_deg"]), 90)
        tag = "%s_%s" % (b["from"], b["to"])
        rows = read_csv(os.path.join(study, "stress.csv"))
        band_row = [x for x in rows if x["region"] == "band"][0]
        if b["kind"] != "none":
            self.assertAlmostEqual(float(band_row["mohr_coulomb_deg"]), 45 + float(band_row["phi_deg"]) / 2, places=5)
            self.assertGreater(float(band_row["phi_deg"]), 5)
        spec = [x for x in rows if x["region"] == "specimen"][0]
        self.assertGreater(float(spec["phi_deg"]), 5)
        self.assertTrue(math.isfinite(float(spec["psi_deg"])))
        sl = read_csv(os.path.join(study, "slice_%s.csv" % tag))
        self.assertGreater(len(sl), 20)
        self.assertTrue(all(float(x["force"]) >= 0 for x in sl))
        hist = read_csv(os.path.join(study, "histograms_%s.csv" % tag))
        self.assertEqual(sorted(set(h["field"] for h in hist)), ["eps_s", "rotation_deg"])
        self.assertEqual(len([h for h in hist if h["field"] == "eps_s"]), 40)
        # The band at the peak as the band volume of the increments before it.
        peaked = os.path.join(self.tmp, "peaked")
        r = run("analyze", out, "-o", peaked, "--figures", "none", "--peak-band", "--band-thickness", "10", "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        macro = read_json(os.path.join(peaked, "macroscopic.json"))
        rows = [x for x in read_csv(os.path.join(peaked, "stress.csv")) if x["region"] == "band"]
        peak_bands = [b for b in read_csv(os.path.join(peaked, "bands.csv"))
                      if float(b["axial_strain_from"]) <= macro["axial_strain_at_peak"] <= float(b["axial_strain_to"])]
        self.assertTrue(peak_bands)
        strains = {(b["from"], b["to"]): float(b["axial_strain_to"]) for b in read_csv(os.path.join(peaked, "bands.csv"))}
        for x in rows:
            before = strains[(x["from"], x["to"])] < macro["axial_strain_at_peak"]
            if peak_bands[0]["kind"] != "none":
                self.assertEqual(x["band_source"], "peak" if before else "own", x)
                if before:
                    self.assertGreater(int(x["n_grains"]), 100, x)
        if peak_bands[0]["kind"] == "none":  # (this small specimen): the fallback, said
            self.assertIn("no band at the peak", r.stdout + r.stderr)
            self.assertTrue(all(x["band_source"] == "own" for x in rows))
        # The PFC3D study's maps: strain since shearing began (every increment from the first
        # shear frame), the band marked by the effective strain of the spherical-angle rotation.
        cum = os.path.join(self.tmp, "cumulative")
        r = run("analyze", out, "-o", cum, "--figures", "none", "--cumulative", "--increment", "0.02",
                "--band-field", "effective_strain", "--effective-rotation", "spherical", "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = read_csv(os.path.join(cum, "bands.csv"))
        incs = sorted(set((int(b["from"]), int(b["to"])) for b in rows), key=lambda p: p[1])
        self.assertEqual(len(set(a for a, _ in incs)), 1, incs)  # one start
        e0 = float(rows[0]["axial_strain_from"])
        ends = sorted(set(float(b["axial_strain_to"]) for b in rows))
        for k, e in enumerate(ends, 1):
            self.assertAlmostEqual(e - e0, 0.02 * k, delta=0.006, msg=ends)
        # The effective strain grows as the strain accumulates (its mean over the grains).
        def mean_eff(pair):
            g = read_csv(os.path.join(cum, "grains_%d_%d.csv" % pair))
            v = [float(x["effective_strain"]) for x in g if x["effective_strain"]]
            return sum(v) / len(v)
        self.assertLess(mean_eff(incs[0]), mean_eff(incs[-1]))
        r = run("analyze", out, "-o", cum, "--cumulative", "--strains", "0.04", "0.06")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--cumulative", r.stderr)
        # A missing step: exit 2, naming the steps present.
        r = run("analyze", out, "--frames", "1", "2", "-o", dest)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no frame at step 1", r.stderr)


@unittest.skipIf(QUICK, "GRAINLAB_TEST_QUICK")
class GrownSpecimen(unittest.TestCase):
    """The LS-DEM study's example, shrunk to 150 grains: a specimen grown in place
    (start = "grown") restarted from checkpoints during the growth, at its end and during the
    relaxation continues in the same bits as the uninterrupted run."""

    def test_restart_during_growth_is_bitwise(self):
        tmp = tempfile.mkdtemp(prefix="grainlab_grown_")
        sets = []
        for kv in ("generate.0.count=150", "generate.0.cylinder_radius=0.0008", "wall.mould.radius=0.0008",
                   "triaxial.growth_steps=1000", "simulation.steps=1400", "output.checkpoint_every=250",
                   "output.checkpoints_kept=10", "output.history_every=50", "template.0.variants=2"):
            sets += ["--set", kv]
        whole = os.path.join(tmp, "whole")
        r = run("run", os.path.join(EXAMPLES, "triaxial_lsdem_study.toml"), "-o", whole, "-q", "-j", "1", *sets)
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = read_csv(os.path.join(whole, "history.csv"))
        self.assertEqual({r["stage"] for r in rows}, {"growth"})
        with open(os.path.join(whole, "history.csv")) as f:
            last = f.read().splitlines()[-1]
        for ck in (500, 1000, 1250):
            out = os.path.join(tmp, "from_%d" % ck)
            r = run("run", "--restart", os.path.join(whole, "checkpoints", "step_%012d.ckpt" % ck), "-o", out, "-q",
                    "-j", "2")
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(out, "history.csv")) as f:
                self.assertEqual(f.read().splitlines()[-1], last, "restart from step %d" % ck)


class AnalyzeTables(unittest.TestCase):
    """`grainlab analyze --tables` on measured-style grain tables: a synthetic shear band with
    known plane, thickness and grain rotations; bad tables give exit 2 with file and line."""

    @classmethod
    def setUpClass(cls):
        import math
        import random
        cls.tmp = tempfile.mkdtemp(prefix="grainlab_analyze_")
        rnd = random.Random(3)
        n, t, gamma = 28, 3.0, 0.05  # the band holds 12 % of the grains
        incl, azim = math.radians(60), math.radians(120)
        nrm = (math.sin(incl) * math.cos(azim), math.sin(incl) * math.sin(azim), math.cos(incl))
        # dip direction: in the plane, steepest: n x (z x n) normalised
        zx = (-nrm[1], nrm[0], 0.0)
        dip = (nrm[1] * zx[2] - nrm[2] * zx[1], nrm[2] * zx[0] - nrm[0] * zx[2], nrm[0] * zx[1] - nrm[1] * zx[0])
        ln = math.sqrt(sum(c * c for c in dip))
        dip = tuple(c / ln for c in dip)
        c = (n - 1) / 2
        cls.tables = [os.path.join(cls.tmp, "scan%d.csv" % k) for k in range(2)]
        with open(cls.tables[0], "w") as a, open(cls.tables[1], "w") as b:
            a.write("# synthetic scan\nid,x,y,z,qw,qx,qy,qz,volume\n")
            b.write("id,x,y,z,qw,qx,qy,qz,volume\n")
            k = 0
            for i in range(n):
                for j in range(n):
                    for l in range(n):
                        x = [i + rnd.uniform(-0.25, 0.25), j + rnd.uniform(-0.25, 0.25), l + rnd.uniform(-0.25, 0.25)]
                        d = sum(nrm[q] * (x[q] - c) for q in range(3))
                        s = min(max(d + t / 2, 0.0), t)
                        y = [x[q] + gamma * s * dip[q] for q in range(3)]
                        # grains inside the band turn by 10 degrees about z
                        ang = math.radians(10) if abs(d) < t / 2 else 0.0
                        v = math.pi / 6  # unit diameter
                        a.write("%d,%.10f,%.10f,%.10f,1,0,0,0,%.10f\n" % (k, x[0], x[1], x[2], v))
                        b.write("%d,%.10f,%.10f,%.10f,%.12f,0,0,%.12f,%.10f\n" % (k, y[0], y[1], y[2], math.cos(ang / 2),
                                                                              math.sin(ang / 2), v))
                        k += 1

    def test_band_plane_thickness_and_rotations(self):
        dest = os.path.join(self.tmp, "out")
        r = run("analyze", "--tables", *self.tables, "-o", dest, "--figures", "none", "-j", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        bands = read_csv(os.path.join(dest, "bands.csv"))
        self.assertEqual(len(bands), 1)
        b = bands[0]
        self.assertEqual((b["from"], b["to"], b["kind"]), ("scan0", "scan1", "single"))
        self.assertAlmostEqual(float(b["inclination_deg"]), 60, delta=1)
        self.assertAlmostEqual(float(b["orientation_deg"]), 120, delta=2)
        self.assertAlmostEqual(float(b["thickness_d50"]), 3, delta=0.3)
        self.assertAlmostEqual(float(b["d50"]), 1.0, places=6)
        grains = read_csv(os.path.join(dest, "grains_scan0_scan1.csv"))
        inside = [g for g in grains if g["in_band"] == "1" and g["boundary"] == "0"]
        self.assertGreater(len(inside), 500)
        turned = sum(abs(float(g["rotation_deg"]) - 10) < 1e-6 for g in inside)
        self.assertGreater(turned, 0.8 * len(inside))
        self.assertFalse(os.path.exists(os.path.join(dest, "stress.csv")) and
                         len(read_csv(os.path.join(dest, "stress.csv"))) > 0, "no contacts, no stresses")
        # The default measurement spheres: three on the axis; one grain (volume pi/6) per unit
        # volume: porosity 1 - pi/6 in each.
        import math
        por = read_csv(os.path.join(dest, "porosity.csv"))
        self.assertEqual(len(por), 6)  # 3 spheres x 2 tables
        for p in por:
            self.assertAlmostEqual(float(p["porosity"]), 1 - math.pi / 6, delta=0.03, msg=p)
        # The same bits on one thread.
        one = os.path.join(self.tmp, "one")
        r = run("analyze", "--tables", *self.tables, "-o", one, "--figures", "none", "-j", "1")
        self.assertEqual(r.returncode, 0, r.stderr)
        for f in ("bands.csv", "grains_scan0_scan1.csv", "profiles_scan0_scan1.csv", "porosity.csv"):
            with open(os.path.join(dest, f)) as a, open(os.path.join(one, f)) as b:
                self.assertEqual(a.read(), b.read(), f)

    def test_bad_tables(self):
        bad = os.path.join(self.tmp, "bad.csv")
        with open(bad, "w") as f:
            f.write("id,x,y,z\n1,0,0,0\n2,0,zero,0\n")
        r = run("analyze", "--tables", self.tables[0], bad)
        self.assertEqual(r.returncode, 2)
        self.assertIn("bad.csv:3: column 'y': 'zero' is not a finite number", r.stderr)
        with open(bad, "w") as f:
            f.write("id,x,z\n1,0,0\n")
        r = run("analyze", "--tables", self.tables[0], bad)
        self.assertEqual(r.returncode, 2)
        self.assertIn("bad.csv:1: the header has no column 'y'", r.stderr)
        r = run("analyze", "--tables", self.tables[0])
        self.assertEqual(r.returncode, 2)
        self.assertIn("at least two", r.stderr)
        r = run("analyze", os.path.join(self.tmp, "nowhere"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("no frames/ folder", r.stderr)
        spheres = os.path.join(self.tmp, "spheres.csv")
        with open(spheres, "w") as f:
            f.write("x,y,z,radius\n13.5,13.5,13.5,-1\n")
        r = run("analyze", "--tables", *self.tables, "--spheres", spheres, "-o", os.path.join(self.tmp, "bad_spheres"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("spheres.csv:2: radius must be > 0", r.stderr)


EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples")


def read_vtu(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


class Geometry(unittest.TestCase):
    """The examples of clumps, mesh walls, periodic cells and 2D run through the command (a
    few hundred steps), their frames read by VTK, and the analysis takes clumps as grains."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="grainlab_geometry_")

    def example(self, name, duration):
        """Runs examples/<name>.toml for `duration` [s] with a frame every 300 steps."""
        out = os.path.join(self.tmp, name)
        r = run("run", os.path.join(EXAMPLES, name + ".toml"), "-o", out, "-j", "2", "-q",
                "--set", f"simulation.duration={duration}", "--set", "output.frame_every=300")
        self.assertEqual(r.returncode, 0, r.stderr)
        return out

    def frames(self, out, prefix):
        return sorted(f for f in os.listdir(os.path.join(out, "frames")) if f.startswith(prefix))

    def test_clump_pour_and_its_analysis(self):
        toml = os.path.join(EXAMPLES, "clump_pour.toml")
        out = os.path.join(self.tmp, "clumps")
        r = run("run", toml, "-o", out, "-j", "2", "-q", "--set", "simulation.duration=0.003",
                "--set", "output.frame_every=1000")
        self.assertEqual(r.returncode, 0, r.stderr)
        info = read_json(os.path.join(out, "run.json"))
        self.assertEqual(info["clumps"], 1500)
        parts, bodies = self.frames(out, "particles_"), self.frames(out, "bodies_")
        self.assertEqual(len(parts), len(bodies))
        p = read_vtu(os.path.join(out, "frames", parts[-1]))
        b = read_vtu(os.path.join(out, "frames", bodies[-1]))
        self.assertEqual(p.GetNumberOfPoints(), info["particles"])
        self.assertEqual(b.GetNumberOfPoints(), 1500)
        member_of = vtk_to_numpy(p.GetPointData().GetArray("body"))
        ids = set(vtk_to_numpy(b.GetPointData().GetArray("id")).tolist())
        self.assertTrue(set(member_of.tolist()) <= ids, "every member names its clump")
        self.assertTrue(ids.isdisjoint(vtk_to_numpy(p.GetPointData().GetArray("id")).tolist()), "clump ids are their own")
        steps = [int(f[10:22]) for f in parts]
        r = run("analyze", out, "--frames", str(steps[0]), str(steps[-1]))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("1500 grains", r.stdout + r.stderr)

    def test_rotating_drum_with_an_stl(self):
        out = self.example("rotating_drum", 8e-4)
        walls = self.frames(out, "walls_")
        self.assertGreaterEqual(len(walls), 2)
        m = read_vtu(os.path.join(out, "frames", walls[-1]))
        self.assertEqual(m.GetNumberOfCells(), 1728)
        rows = read_csv(os.path.join(out, "history.csv"))
        self.assertIn("drum_tz", rows[0])

    def test_periodic_shear_cell(self):
        out = self.example("periodic_shear", 1e-3)
        rows = read_csv(os.path.join(out, "history.csv"))
        for c in ("cell_volume", "cell_stress_zz", "cell_stress_zx"):
            self.assertIn(c, rows[0])
        self.assertAlmostEqual(float(rows[0]["cell_volume"]), 0.012 * 0.012 * 0.010, places=15)
        p = read_vtu(os.path.join(out, "frames", self.frames(out, "particles_")[-1]))
        self.assertIsNotNone(p.GetPointData().GetArray("image"))
        self.assertEqual(p.GetFieldData().GetArray("PERIOD_X").GetValue(0), 0.012)

    def test_biaxial_2d(self):
        out = self.example("biaxial_2d", 0.01)
        rows = read_csv(os.path.join(out, "history.csv"))
        self.assertAlmostEqual(float(rows[0]["cell_area"]), 0.06 * 0.12, places=12)
        self.assertGreater(float(rows[0]["porosity"]), 0.4)
        discs = self.frames(out, "discs_")
        d = read_vtu(os.path.join(out, "frames", discs[-1]))
        info = read_json(os.path.join(out, "run.json"))
        self.assertEqual(d.GetNumberOfCells(), info["particles"])
        pts = vtk_to_numpy(d.GetPoints().GetData())
        self.assertEqual(abs(pts[:, 2]).max(), 0.0)
        steps = [int(f[6:18]) for f in discs]
        r = run("analyze", out, "--frames", str(steps[0]), str(steps[-1]))
        self.assertEqual(r.returncode, 2)
        self.assertIn("2D run", r.stderr)


@unittest.skipIf(QUICK, "GRAINLAB_TEST_QUICK")
class CrushableEnsemble(unittest.TestCase):
    """scripts/crushable_ensemble.sh on the small crushable biaxial example, shrunk: one prepared
    specimen, two members restarting from it run by GNU parallel, a Slurm array written, the
    results gathered in one table; a member interrupted goes on from its own checkpoint."""

    def test_prepare_run_gather(self):
        script = os.path.join(EXAMPLES, "..", "scripts", "crushable_ensemble.sh")
        tmp = tempfile.mkdtemp(prefix="grainlab_ensemble_")
        env = dict(os.environ, GRAINLAB=GRAINLAB, OMP_NUM_THREADS="1")
        sets = []
        for kv in ("generate.0.count=60", "biaxial.growth_steps=2000", "biaxial.settle_steps=100",
                   "biaxial.target_axial_strain=0.004", "biaxial.frame_every_strain=0", "breakage.strength=1e6",
                   "output.history_every=500"):
            sets += ["--set", kv]
        sh = lambda *a: subprocess.run(["bash", script, *a], capture_output=True, text=True, env=env, cwd=SCRATCH)
        r = sh("prepare", os.path.join(EXAMPLES, "biaxial_crushable_small.toml"), tmp, "-q", *sets)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        prepared = read_csv(os.path.join(tmp, "prepared", "history.csv"))
        self.assertEqual(prepared[-1]["stage"], "shear")
        self.assertEqual(prepared[-1]["axial_strain"], "0")
        self.assertEqual(prepared[-1]["splits"], "0")  # (prepared unbreakable)
        r = sh("jobs", tmp, "--strengths", "1e6", "--seeds", "1 2", "--unbreakable")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(tmp, "jobs.txt")) as f:
            self.assertEqual(len(f.read().splitlines()), 3)
        r = sh("slurm", tmp, "--time", "01:00:00")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(tmp, "ensemble.slurm")) as f:
            self.assertIn("#SBATCH --array=1-3", f.read())
        r = sh("run", tmp, "-j", "2")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        r = sh("gather", tmp)
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = read_csv(os.path.join(tmp, "ensemble.csv"))
        self.assertEqual([(row["strength"], row["seed"]) for row in rows], [("1000000.0", "1"), ("1000000.0", "2"), ("inf", "0")])
        self.assertTrue(all(row["complete"] == "1" for row in rows), rows)
        self.assertEqual(rows[2]["splits"], "0")
        for row in rows:
            self.assertAlmostEqual(float(row["final_axial_strain"]), 0.004, delta=5e-4)
        summary = read_csv(os.path.join(tmp, "ensemble_summary.csv"))
        self.assertEqual([s["members"] for s in summary], ["2", "1"])
        for row in rows:  # the size distribution's mass slope, from the history's column
            self.assertGreater(float(row["initial_psd_mass_slope"]), 1.0)
        # The study's ensemble figures and summary (scripts/plot_crushable_study.py).
        plot = os.path.join(EXAMPLES, "..", "scripts", "plot_crushable_study.py")
        figs = os.path.join(tmp, "study")
        r = subprocess.run(["/usr/bin/python3", plot, tmp, figs], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("response.png", "peaks.png"):
            self.assertTrue(os.path.getsize(os.path.join(figs, name)) > 1000, name)
        with open(os.path.join(figs, "study.json")) as f:
            study = json.load(f)
        self.assertEqual(study["tau_f0 = 1.0 MPa"]["members"], 2)
        peaks = [float(row["peak_deviator_stress"]) for row in rows[:2]]
        self.assertAlmostEqual(study["tau_f0 = 1.0 MPa"]["peak_deviator_stress_mean"], sum(peaks) / 2, delta=1e-6 * abs(peaks[0]))
        self.assertEqual(study["unbreakable"]["members"], 1)
        # A member already complete is not run again.
        r = sh("member", tmp, "tau1e6_seed1")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("completed already", r.stdout)


class AnalyzeBiaxial(unittest.TestCase):
    """grainlab analyze on a 2D biaxial run: the study's tables and every figure of
    scripts/plot_biaxial.py."""

    def test_tables_and_figures(self):
        out = tempfile.mkdtemp(prefix="grainlab_analyze2d_")
        sets = []
        for kv in ("generate.0.count=60", "biaxial.growth_steps=2000", "biaxial.settle_steps=100",
                   "biaxial.target_axial_strain=0.006", "biaxial.frame_every_strain=0.002", "breakage.strength=3e5",
                   "output.history_every=500"):
            sets += ["--set", kv]
        r = run("run", os.path.join(EXAMPLES, "biaxial_crushable_small.toml"), "-o", out, "-q", "-j", "1", *sets)
        self.assertEqual(r.returncode, 0, r.stderr)
        r = run("analyze", out, "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        dest = os.path.join(out, "analysis")
        for name in ("response.png", "psd.png", "fractal.png", "bands.png", "mobilisation.png", "speeds.png"):
            self.assertTrue(os.path.getsize(os.path.join(dest, name)) > 1000, name)
        maps = [f for f in os.listdir(dest) if f.startswith("maps_") and f.endswith(".png")]
        strong = [f for f in os.listdir(dest) if f.startswith("strong_") and f.endswith(".png")]
        self.assertEqual(len(maps), 1)  # the last frame's
        self.assertEqual(len(strong), 1)
        rows = read_csv(os.path.join(dest, "fractal.csv"))
        self.assertGreaterEqual(len(rows), 3)
        with open(os.path.join(dest, "macroscopic.json")) as f:
            macro = json.load(f)
        self.assertEqual(macro["dimension"], 2)
        self.assertEqual(macro["friction"], 0.5)


if __name__ == "__main__":
    unittest.main(verbosity=2)
