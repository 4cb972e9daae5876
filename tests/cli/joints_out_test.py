#!/usr/bin/env python3
"""`tensepose deform --joints-out` and the `regionless_joints` stats key (issue 9).

Properties: the joint transforms written by --joints-out reproduce the pose's fixed joints
(position and rotation) and map each joint's rest position to its solved position; applying
the end joint's transform to the vertices nearest the end joint gives where deform put them
(the nearest has weight 1, so it moves rigidly with it); --stats of deform and weights
report regionless_joints (empty for this tube); an unwritable --joints-out path fails before
any output file is written.

    joints_out_test.py PATH/TO/tensepose
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
TOOL = sys.argv.pop(1) if len(sys.argv) > 1 else "tensepose"
from cli_test import read_obj_vertices, tube_obj  # noqa: E402


def rotate(q, v):
    x, y, z, w = q
    u = (x, y, z)
    t = [2 * (u[1] * v[2] - u[2] * v[1]), 2 * (u[2] * v[0] - u[0] * v[2]), 2 * (u[0] * v[1] - u[1] * v[0])]
    c = [u[1] * t[2] - u[2] * t[1], u[2] * t[0] - u[0] * t[2], u[0] * t[1] - u[1] * t[0]]
    return [v[i] + w * t[i] + c[i] for i in range(3)]


class JointsOutTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        d = self.dir.name
        self.mesh = os.path.join(d, "tube.obj")
        self.rest = tube_obj(self.mesh, rings=25, sides=12)
        self.skeleton = os.path.join(d, "skeleton.json")
        with open(self.skeleton, "w") as f:
            json.dump({"joints": [{"id": "a", "position": [0.25, 0, 0]}, {"id": "b", "position": [3, 0, 0]},
                                  {"id": "c", "position": [5.75, 0, 0]}],
                       "segments": [["a", "b"], ["b", "c"]]}, f)
        s = math.sin(math.pi / 8)
        self.q = [0.0, 0.0, s, math.cos(math.pi / 8)]  # 45 degrees about z
        self.pose = os.path.join(d, "pose.json")
        with open(self.pose, "w") as f:
            json.dump({"joints": [{"id": "a"}, {"id": "c", "position": [5.0, 1.5, 0.0], "rotation": self.q}]}, f)

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([TOOL, *args], capture_output=True, text=True, timeout=120)

    def test_joint_transforms_match_the_pose_and_the_mesh(self):
        out, joints = os.path.join(self.dir.name, "out.obj"), os.path.join(self.dir.name, "joints.json")
        r = self.run_tool("deform", self.mesh, "--skeleton", self.skeleton, "--pose", self.pose, "-o", out,
                          "--joints-out", joints, "--stats")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout)["regionless_joints"], [])
        with open(joints) as f:
            frames = {j["name"]: j for j in json.load(f)["joints"]}
        self.assertEqual(set(frames), {"a", "b", "c"})
        c = frames["c"]
        self.assertTrue(c["fixed"])
        for i in range(3):  # 1e-6: the fixed joint's target, written back as solved
            self.assertAlmostEqual(c["position"][i], [5.0, 1.5, 0.0][i], delta=1e-6)
        self.assertAlmostEqual(abs(sum(a * b for a, b in zip(c["rotation"], self.q))), 1.0, delta=1e-6)
        # The vertex nearest the end joint (the cap centre) has weight 1 and moves rigidly with
        # joint c (1e-6: float output); the cap's ring, a little nearer the next region, within
        # 3% of the ~1.8 it moves.
        moved = read_obj_vertices(out)
        centre = len(self.rest) - 1
        ring = [k for k, v in enumerate(self.rest) if v[0] > 6.0 - 1e-9 and k != centre]
        self.assertTrue(ring)
        for k, tol in [(centre, 1e-5)] + [(k, 0.05) for k in ring]:
            v = self.rest[k]
            expect = [c["position"][i] + x for i, x in
                      enumerate(rotate(c["rotation"], [v[i] - c["rest_position"][i] for i in range(3)]))]
            for i in range(3):
                self.assertAlmostEqual(moved[k][i], expect[i], delta=tol)

    def test_weights_stats_report_regionless_joints(self):
        out = os.path.join(self.dir.name, "w.csv")
        r = self.run_tool("weights", self.mesh, "--skeleton", self.skeleton, "-o", out, "--stats")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout)["regionless_joints"], [])

    def test_unwritable_joints_out_fails_and_writes_nothing(self):
        out = os.path.join(self.dir.name, "never.obj")
        r = self.run_tool("deform", self.mesh, "--skeleton", self.skeleton, "--pose", self.pose, "-o", out,
                          "--joints-out", os.path.join(self.dir.name, "no", "such", "dir", "j.json"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("cannot write", r.stderr)
        self.assertEqual(r.stdout, "")
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
