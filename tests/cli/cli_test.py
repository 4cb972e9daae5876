#!/usr/bin/env python3
"""End-to-end tests of the `tensepose` command-line tool (issue 2 item 8).

Properties: `deform` writes the deformed mesh in the input's vertex order and prints one JSON
object with --stats; a rest pose reproduces the input; `weights` writes rows that sum to 1 per
vertex; `info` reports counts; `rig` writes a GLB whose skin gives back the skeleton (same
weights through --skeleton RIG.glb), a pose array makes keyframes; every bad input exits non-zero with a message on stderr and
nothing on stdout. Meshes are written by the test itself (a closed box-like tube), so nothing
depends on ../shared/meshes.

    cli_test.py PATH/TO/tensepose
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

TOOL = sys.argv.pop(1) if len(sys.argv) > 1 else "tensepose"


def tube_obj(path, rings=12, sides=10, length=6.0, radius=0.5):
    """A capped tube along +x, as OBJ (vertex order: rings, then the two cap centres)."""
    v, f = [], []
    for i in range(rings):
        for j in range(sides):
            a = 2 * math.pi * j / sides
            v.append((length * i / (rings - 1), radius * math.cos(a), radius * math.sin(a)))
    idx = lambda i, j: i * sides + j % sides + 1
    for i in range(rings - 1):
        for j in range(sides):
            f.append((idx(i, j), idx(i, j + 1), idx(i + 1, j)))
            f.append((idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j)))
    v.append((0.0, 0.0, 0.0))
    v.append((length, 0.0, 0.0))
    s, e = len(v) - 1, len(v)
    for j in range(sides):
        f.append((s, idx(0, j + 1), idx(0, j)))
        f.append((e, idx(rings - 1, j), idx(rings - 1, j + 1)))
    with open(path, "w") as out:
        out.writelines("v %.9g %.9g %.9g\n" % p for p in v)
        out.writelines("f %d %d %d\n" % t for t in f)
    return v


def read_obj_vertices(path):
    with open(path) as f:
        return [tuple(map(float, line.split()[1:4])) for line in f if line.startswith("v ")]


class CliTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        d = self.dir.name
        self.mesh = os.path.join(d, "tube.obj")
        self.rest = tube_obj(self.mesh)
        self.skeleton = os.path.join(d, "skeleton.json")
        with open(self.skeleton, "w") as f:
            json.dump({"joints": [{"id": "a", "position": [0.5, 0, 0]}, {"id": "b", "position": [3, 0, 0]},
                                  {"id": "c", "position": [5.5, 0, 0]}],
                       "segments": [["a", "b"], ["b", "c"]], "gamma": 1.0}, f)

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([TOOL, *args], capture_output=True, text=True, timeout=120)

    def write(self, name, content):
        path = os.path.join(self.dir.name, name)
        with open(path, "w") as f:
            f.write(content if isinstance(content, str) else json.dumps(content))
        return path

    def test_deform_keeps_vertex_order_and_prints_stats(self):
        pose = self.write("pose.json", {"joints": [{"id": "a", "fixed": True},
                                                   {"id": "c", "fixed": True, "position": [5.0, 1.5, 0]}]})
        out = os.path.join(self.dir.name, "out.obj")
        r = self.run_tool("deform", self.mesh, "--skeleton", self.skeleton, "--pose", pose, "-o", out, "--stats")
        self.assertEqual(r.returncode, 0, r.stderr)
        stats = json.loads(r.stdout)  # exactly one JSON object on stdout
        for key in ("vertices", "faces", "weights_ms", "build_ms", "solve_ms", "blend_ms",
                    "solver_iterations", "residual"):
            self.assertIn(key, stats)
        self.assertEqual(stats["vertices"], len(self.rest))
        moved = read_obj_vertices(out)
        self.assertEqual(len(moved), len(self.rest))
        # Vertex order kept: vertex 0 (on the fixed end's ring) hardly moves (smoothing lends it
        # a little of the middle joint's motion) while the last vertex, the moved end's cap
        # centre, follows that end 1.5 up.
        self.assertLess(max(abs(a - b) for a, b in zip(moved[0], self.rest[0])), 0.05)
        self.assertGreater(moved[-1][1], 1.0)

    def test_rest_pose_reproduces_the_input(self):
        pose = self.write("rest.json", {"joints": [{"id": "b", "fixed": True}]})
        out = os.path.join(self.dir.name, "rest.obj")
        r = self.run_tool("deform", self.mesh, "--skeleton", self.skeleton, "--pose", pose, "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        worst = max(max(abs(a - b) for a, b in zip(p, q)) for p, q in zip(read_obj_vertices(out), self.rest))
        self.assertLess(worst, 1e-5)  # float32 OBJ round trip of a 6-unit mesh, 1e-6 relative

    def test_weights_rows_sum_to_one(self):
        out = os.path.join(self.dir.name, "w.csv")
        r = self.run_tool("weights", self.mesh, "--skeleton", self.skeleton, "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        sums = {}
        with open(out) as f:
            self.assertEqual(f.readline().strip(), "vertex,joint,weight")
            for line in f:
                v, joint, w = line.strip().split(",")
                self.assertIn(joint, ("a", "b", "c"))
                sums[int(v)] = sums.get(int(v), 0.0) + float(w)
        self.assertEqual(len(sums), len(self.rest))
        self.assertLess(max(abs(s - 1) for s in sums.values()), 1e-6)  # 9 printed digits

    def read_weights(self, path):
        """{vertex: {joint: weight}} from a `weights` CSV."""
        rows = {}
        with open(path) as f:
            self.assertEqual(f.readline().strip(), "vertex,joint,weight")
            for line in f:
                v, joint, w = line.strip().split(",")
                rows.setdefault(int(v), {})[joint] = float(w)
        return rows

    def test_painted_regions_of_a_skeleton_document_shape_the_weights(self):
        # The last three rings (x >= 4.9) and their cap centre painted into joint "a" at the other
        # end: the server's region brush stores such paint in the skeleton document's `regions`,
        # and the CLI must smooth the painted regions as the server does, not drop them. The last
        # two rings lie deep enough in the paint for "a" to lead after the smoothing.
        with open(self.skeleton) as f:
            doc = json.load(f)
        cap = len(self.rest) - 1
        painted = self.write("painted.json", dict(doc, regions=[
            {"joint": "a", "vertices": list(range(90, 120)) + [cap]}]))
        last_rings = list(range(100, 120)) + [cap]
        plain_csv, painted_csv = (os.path.join(self.dir.name, n) for n in ("plain.csv", "painted.csv"))
        for skeleton, out in ((self.skeleton, plain_csv), (painted, painted_csv)):
            r = self.run_tool("weights", self.mesh, "--skeleton", skeleton, "-o", out)
            self.assertEqual(r.returncode, 0, r.stderr)
        plain, paint = self.read_weights(plain_csv), self.read_weights(painted_csv)
        for v in last_rings:
            self.assertEqual(max(plain[v], key=plain[v].get), "c", v)
            self.assertEqual(max(paint[v], key=paint[v].get), "a", v)
            self.assertLess(abs(sum(paint[v].values()) - 1), 1e-6)  # 9 printed digits
        # Far from the paint (the first rings, next to "a" anyway, and the middle) rows keep
        # their joints.
        for v in range(0, 50):
            self.assertEqual(max(plain[v], key=plain[v].get), max(paint[v], key=paint[v].get), v)
        bad = {
            "unknown joint": [{"joint": "zz", "vertices": [0]}],
            "vertex out of range": [{"joint": "a", "vertices": [len(self.rest)]}],
            "vertex twice": [{"joint": "a", "vertices": [3]}, {"joint": "b", "vertices": [3]}],
        }
        for name, regions in bad.items():
            path = self.write("bad-" + name.replace(" ", "-") + ".json", dict(doc, regions=regions))
            r = self.run_tool("weights", self.mesh, "--skeleton", path, "-o", plain_csv)
            self.assertNotEqual(r.returncode, 0, name)
            self.assertIn("regions", r.stderr, name)
            self.assertEqual(r.stdout, "", name)

    def test_info_reports_counts(self):
        r = self.run_tool("info", self.mesh)
        self.assertEqual(r.returncode, 0, r.stderr)
        info = json.loads(r.stdout)
        self.assertEqual(info["vertices"], len(self.rest))
        self.assertEqual(info["components"], 1)
        self.assertEqual(info["boundary_edges"], 0)

    def test_bad_inputs_exit_non_zero_with_a_message(self):
        pose = self.write("pose.json", {"joints": [{"id": "a", "fixed": True}]})
        out = os.path.join(self.dir.name, "o.obj")
        cases = {
            "missing mesh": ("deform", "/nonexistent.obj", "--skeleton", self.skeleton, "--pose", pose, "-o", out),
            "corrupt mesh": ("info", self.write("bad.off", "OFF\n99999 9 0\n1 2\n")),
            "unknown joint in pose": ("deform", self.mesh, "--skeleton", self.skeleton, "--pose",
                                      self.write("p2.json", {"joints": [{"id": "nope"}]}), "-o", out),
            "malformed pose": ("deform", self.mesh, "--skeleton", self.skeleton, "--pose",
                               self.write("p3.json", "{\"joints\": ["), "-o", out),
            "nan in skeleton": ("weights", self.mesh, "--skeleton",
                                self.write("s2.json", '{"joints":[{"id":"a","position":[NaN,0,0]}],"segments":[]}'), "-o", out),
            "joint far outside": ("weights", self.mesh, "--skeleton",
                                  self.write("s3.json", {"joints": [{"id": "a", "position": [0, 90, 0]}], "segments": []}), "-o", out),
            "unknown option": ("info", self.mesh, "--frobnicate", "1"),
            "bad output format": ("deform", self.mesh, "--skeleton", self.skeleton, "--pose", pose, "-o", "x.xyz"),
            "bad gamma": ("weights", self.mesh, "--skeleton", self.skeleton, "-o", out, "--gamma", "abc"),
            "unknown command": ("frobnicate",),
        }
        for name, args in cases.items():
            with self.subTest(name):
                r = self.run_tool(*args)
                self.assertNotEqual(r.returncode, 0)
                self.assertTrue(r.stderr.strip(), "a message on stderr")
                self.assertEqual(r.stdout, "")

    def test_a_mesh_file_error_names_the_file_once(self):
        # "tensepose: PATH: what is wrong", with PATH once, for each way a mesh file can be bad,
        # read (info, weights, deform) or written (deform -o).
        pose = self.write("pose.json", {"joints": [{"id": "a", "fixed": True}]})
        bad_glb = self.write("bad.glb", "glTF\x02\x00\x00\x00")
        bad_off = self.write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n")
        no_ext = self.write("mesh", "")
        missing = os.path.join(self.dir.name, "missing.obj")
        unwritable = os.path.join(self.dir.name, "no-such-dir", "o.obj")
        out_no_ext = os.path.join(self.dir.name, "out")
        deform = ("deform", self.mesh, "--skeleton", self.skeleton, "--pose", pose, "-o")
        cases = {
            "corrupt GLB": (bad_glb, ("info", bad_glb)),
            "truncated OFF": (bad_off, ("info", bad_off)),
            "truncated OFF for weights": (bad_off, ("weights", bad_off, "--skeleton", self.skeleton, "-o", "w.csv")),
            "missing file": (missing, ("deform", missing, "--skeleton", self.skeleton, "--pose", pose, "-o", "o.obj")),
            "no extension": (no_ext, ("info", no_ext)),
            "unknown extension": ("x.fbx", ("info", "x.fbx")),
            "output without extension": (out_no_ext, (*deform, out_no_ext)),
            "output not writable": (unwritable, (*deform, unwritable)),
        }
        for name, (path, args) in cases.items():
            with self.subTest(name):
                r = self.run_tool(*args)
                self.assertNotEqual(r.returncode, 0)
                self.assertTrue(r.stderr.startswith("tensepose: " + path + ": "), r.stderr)
                self.assertEqual(r.stderr.count(path), 1, r.stderr)

    def test_rig_skeleton_read_back_gives_the_same_weights(self):
        pose = self.write("pose.json", {"joints": [{"id": "a", "fixed": True},
                                                   {"id": "c", "fixed": True, "position": [5.0, 1.5, 0]}]})
        rig = os.path.join(self.dir.name, "rig.glb")
        r = self.run_tool("rig", self.mesh, "--skeleton", self.skeleton, "--pose", pose, "-o", rig, "--stats")
        self.assertEqual(r.returncode, 0, r.stderr)
        stats = json.loads(r.stdout)
        for key in ("vertices", "joints", "keyframes", "bytes", "truncated_vertices",
                    "max_dropped_weight", "unweighted_vertices", "extra_segments"):
            self.assertIn(key, stats)
        self.assertEqual((stats["joints"], stats["keyframes"]), (3, 1))
        with open(rig, "rb") as f:
            self.assertEqual(f.read(4), b"glTF")
        # The skin's skeleton (joints a, b, c at their rest positions, segments along the tree)
        # gives the weights of the JSON skeleton it came from, digit for digit.
        w_json, w_glb = (os.path.join(self.dir.name, n) for n in ("w1.csv", "w2.csv"))
        for skeleton, out in ((self.skeleton, w_json), (rig, w_glb)):
            r = self.run_tool("weights", self.mesh, "--skeleton", skeleton, "-o", out, "--gamma", "1")
            self.assertEqual(r.returncode, 0, r.stderr)
        with open(w_json) as a, open(w_glb) as b:
            self.assertEqual(a.read(), b.read())

    def test_rig_pose_sequence_and_bad_inputs(self):
        poses = self.write("poses.json", [{"joints": []},
                                          {"time": 0.5, "pose": {"joints": [{"id": "a"}, {"id": "c", "position": [5, 1, 0]}]}}])
        rig = os.path.join(self.dir.name, "anim.glb")
        r = self.run_tool("rig", self.mesh, "--skeleton", self.skeleton, "--pose", poses, "-o", rig, "--stats")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout)["keyframes"], 2)
        plain = os.path.join(self.dir.name, "plain.glb")
        rest = self.write("rest.json", {"joints": []})
        self.assertEqual(self.run_tool("deform", self.mesh, "--skeleton", self.skeleton, "--pose", rest,
                                       "-o", plain).returncode, 0)
        cases = {
            "not a .glb output": ("rig", self.mesh, "--skeleton", self.skeleton, "--pose", rest, "-o", "x.obj"),
            "missing pose": ("rig", self.mesh, "--skeleton", self.skeleton, "-o", rig),
            "empty pose array": ("rig", self.mesh, "--skeleton", self.skeleton, "--pose", self.write("e.json", []), "-o", rig),
            "times not increasing": ("rig", self.mesh, "--skeleton", self.skeleton, "--pose",
                                     self.write("t.json", [{"time": 1, "pose": {"joints": []}},
                                                           {"time": 1, "pose": {"joints": []}}]), "-o", rig),
            "unknown joint in the second pose": ("rig", self.mesh, "--skeleton", self.skeleton, "--pose",
                                                 self.write("u.json", [{"joints": []}, {"joints": [{"id": "zz"}]}]), "-o", rig),
            "a GLB without a skin as skeleton": ("weights", self.mesh, "--skeleton", plain, "-o", "w.csv"),
        }
        for name, args in cases.items():
            with self.subTest(name):
                r = self.run_tool(*args)
                self.assertNotEqual(r.returncode, 0)
                self.assertTrue(r.stderr.strip(), "a message on stderr")
                self.assertEqual(r.stdout, "")


if __name__ == "__main__":
    unittest.main()
