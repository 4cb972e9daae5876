#!/usr/bin/env python3
"""Deformation quality: Tensepose against Blender's bone heat weights (bench/quality/README.md).

For every case (mesh + skeleton + a chain of joints) and pose (bend 45 and 90 degrees at the
chain's middle joint, twist 90 degrees of its end, pull of its end), Tensepose solves and
blends (linear and dual-quaternion) and writes its solved joint transforms (--joints-out);
Blender (blender_skin.py, headless) computes bone heat weights on the same mesh and poses its
bones with those same transforms, with linear and preserve-volume skinning. Printed per row:
volume change, folded faces, edge-length distortion (RMS of log length ratio), the smallest
cross-section along the chain under twist relative to rest, and the time to compute weights.

usage: quality.py --tensepose build/release/bin/tensepose [--blender blender | --no-blender]
                  [--meshes DIR] [--only CASE] [--smoothing per-joint|global]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile


def read_obj(path):
    verts, faces = [], []
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            verts.append([float(x) for x in t[1:4]])
        elif t[0] == "f":
            idx = [int(x.split("/")[0]) - 1 for x in t[1:]]
            for k in range(1, len(idx) - 1):
                faces.append([idx[0], idx[k], idx[k + 1]])
    return verts, faces


def sub(a, b): return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
def add(a, b): return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
def mul(a, s): return [a[0] * s, a[1] * s, a[2] * s]
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def norm(a): return math.sqrt(dot(a, a))
def unit(a): return mul(a, 1.0 / norm(a))


def quat(axis, angle):  # [x, y, z, w]
    a = unit(axis)
    s = math.sin(angle / 2)
    return [a[0] * s, a[1] * s, a[2] * s, math.cos(angle / 2)]


def rotate(q, v):
    u, w = q[:3], q[3]
    t = mul(cross(u, v), 2.0)
    return add(add(v, mul(t, w)), cross(u, t))


def quat_matrix(q):
    x, y, z, w = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


# ---- cases ----

def bar_case(tmp, radius, length=10.0, rings=81, sides=32):
    """The issue's bar: 7 joints on the axis at x = 0.5, 2, ..., 9.5, given by position."""
    v = []
    for i in range(rings):
        for j in range(sides):
            a = 2 * math.pi * j / sides
            v.append([length * i / (rings - 1), radius * math.cos(a), radius * math.sin(a)])
    f = []
    for i in range(rings - 1):
        for j in range(sides):
            a, b = i * sides + j, i * sides + (j + 1) % sides
            f += [[a, b, a + sides], [b, b + sides, a + sides]]
    s, e = len(v), len(v) + 1
    v += [[0, 0, 0], [length, 0, 0]]
    for j in range(sides):
        f += [[s, (j + 1) % sides, j], [e, (rings - 1) * sides + j, (rings - 1) * sides + (j + 1) % sides]]
    path = os.path.join(tmp, "bar_%g.obj" % radius)
    with open(path, "w") as out:
        out.writelines("v %.9g %.9g %.9g\n" % tuple(p) for p in v)
        out.writelines("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in f)
    joints = [("j%d" % k, [0.5 + 1.5 * k, 0, 0]) for k in range(7)]
    segments = [("j%d" % k, "j%d" % (k + 1)) for k in range(6)]
    return path, joints, segments


def tgf_skeleton(path):
    joints, segments, part = [], [], 0
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "#":
            part += 1
            continue
        if part == 0:
            joints.append(("j" + t[0], [float(x) for x in t[1:4]]))
        elif part == 1:
            segments.append(("j" + t[0], "j" + t[1]))
    return joints, segments


SPOT = [("hips", [0, 0.1, 0.75]), ("chest", [0, 0.1, 0.1]), ("neck", [0, 0.3, -0.25]),
        ("head", [0, 0.55, -0.45]), ("fl_top", [-0.22, -0.1, 0.05]), ("fl_knee", [-0.22, -0.4, 0.03]),
        ("fl_foot", [-0.23, -0.62, 0.0]), ("fr_top", [0.22, -0.1, 0.05]), ("fr_knee", [0.22, -0.4, 0.03]),
        ("fr_foot", [0.23, -0.62, 0.0]), ("hl_top", [-0.2, -0.1, 0.75]), ("hl_knee", [-0.2, -0.4, 0.77]),
        ("hl_foot", [-0.19, -0.62, 0.79]), ("hr_top", [0.2, -0.1, 0.75]), ("hr_knee", [0.2, -0.4, 0.77]),
        ("hr_foot", [0.19, -0.62, 0.79])]
SPOT_SEGMENTS = [("hips", "chest"), ("chest", "neck"), ("neck", "head"), ("chest", "fl_top"),
                 ("fl_top", "fl_knee"), ("fl_knee", "fl_foot"), ("chest", "fr_top"), ("fr_top", "fr_knee"),
                 ("fr_knee", "fr_foot"), ("hips", "hl_top"), ("hl_top", "hl_knee"), ("hl_knee", "hl_foot"),
                 ("hips", "hr_top"), ("hr_top", "hr_knee"), ("hr_knee", "hr_foot")]


def cases(tmp, meshes):
    out = []
    for r in (0.3, 1.0):
        path, j, s = bar_case(tmp, r)
        out.append(("bar r=%g" % r, path, j, s, ["j0", "j3", "j6"], True))
    j, s = tgf_skeleton(os.path.join(meshes, "arm.tgf"))
    out.append(("arm", os.path.join(meshes, "arm.obj"), j, s, ["j1", "j3", "j5"], True))
    j, s = tgf_skeleton(os.path.join(meshes, "hand.tgf"))
    # The index finger: palm j2, then j14 .. j17 to the tip.
    out.append(("hand", os.path.join(meshes, "hand_surface.obj"), j, s, ["j14", "j15", "j17"], True))
    out.append(("spot", os.path.join(meshes, "spot.obj"), SPOT, SPOT_SEGMENTS,
                ["hl_top", "hl_knee", "hl_foot"], True))
    return out


# ---- poses ----

def poses(joints, chain):
    """Targets {joint: (position, rotation)}: the chain's root fixed at rest; bend: the middle
    joint fixed at rest turned by half the angle and the end swung about it by the angle;
    twist: the end turned 90 degrees about the root-end line; pull: the end moved away from
    the root by 20% of their distance."""
    pos = dict(joints)
    r, m, e = (pos[n] for n in chain)
    d = unit(sub(e, r))
    side = cross(d, [0, 0, 1]) if abs(d[2]) < 0.9 else cross(d, [1, 0, 0])
    identity = [0, 0, 0, 1]
    root = {chain[0]: (r, identity)}
    out = {}
    for deg in (45, 90):
        q, half = quat(side, math.radians(deg)), quat(side, math.radians(deg) / 2)
        out["bend %d" % deg] = {**root, chain[1]: (m, half), chain[2]: (add(m, rotate(q, sub(e, m))), q)}
    out["twist 90"] = {**root, chain[2]: (e, quat(d, math.pi / 2))}
    out["pull"] = {**root, chain[2]: (add(e, mul(d, 0.2 * norm(sub(e, r)))), identity)}
    return out


# ---- measures ----

def volume(v, f):
    return sum(dot(v[a], cross(v[b], v[c])) for a, b, c in f) / 6.0


def normals(v, f):
    return [cross(sub(v[b], v[a]), sub(v[c], v[a])) for a, b, c in f]


def edges(f):
    e = {}
    for k, (a, b, c) in enumerate(f):
        for x, y in ((a, b), (b, c), (c, a)):
            e.setdefault((min(x, y), max(x, y)), []).append(k)
    return e


def angle(u, v):
    nu, nv = norm(u), norm(v)
    if nu == 0 or nv == 0:
        return 0.0
    return math.acos(max(-1.0, min(1.0, dot(u, v) / (nu * nv))))


def folded(rest, moved, f, edge_faces):
    """Faces that fold over a neighbour: the angle between their normals grew by more than 90
    degrees from rest (a crease of a flat region, or a right-angle edge turned inside out)."""
    nr, nm = normals(rest, f), normals(moved, f)
    bad = set()
    for fs in edge_faces.values():
        if len(fs) == 2:
            a, b = fs
            if angle(nm[a], nm[b]) > angle(nr[a], nr[b]) + math.pi / 2:
                bad.update(fs)
    return len(bad)


def edge_rms(rest, moved, edge_faces):
    s, n = 0.0, 0
    for a, b in edge_faces:
        lr, lm = norm(sub(rest[a], rest[b])), norm(sub(moved[a], moved[b]))
        if lr > 0 and lm > 0:
            s += math.log(lm / lr) ** 2
            n += 1
    return math.sqrt(s / n)


def min_section(rest, moved, used, chain_rest, chain_moved, bins=20):
    """Smallest mean squared distance to the chain (root to end) over bins along it, relative
    to rest: the candy-wrapper collapse of a twist."""
    a, b = chain_rest
    am, bm = chain_moved
    axis, axis_m = sub(b, a), sub(bm, am)
    length2, length2_m = dot(axis, axis), dot(axis_m, axis_m)
    sums = [[0.0, 0.0, 0] for _ in range(bins)]
    for v in used:
        t = dot(sub(rest[v], a), axis) / length2
        if not 0.05 < t < 0.95:
            continue
        rr = norm(sub(rest[v], add(a, mul(axis, t))))
        if rr > 0.6 * math.sqrt(length2):
            continue
        tm = dot(sub(moved[v], am), axis_m) / length2_m
        rm = norm(sub(moved[v], add(am, mul(axis_m, tm))))
        k = min(bins - 1, int((t - 0.05) / 0.9 * bins))
        sums[k][0] += rr * rr
        sums[k][1] += rm * rm
        sums[k][2] += 1
    return min(s[1] / s[0] for s in sums if s[2] > 0)


def matrix_of(joint):
    """Row-major 4x4 of x -> position + R (x - rest_position)."""
    R = quat_matrix(joint["rotation"])
    p, c = joint["position"], joint["rest_position"]
    t = [p[i] - sum(R[i][k] * c[k] for k in range(3)) for i in range(3)]
    return [R[0][0], R[0][1], R[0][2], t[0], R[1][0], R[1][1], R[1][2], t[1],
            R[2][0], R[2][1], R[2][2], t[2], 0, 0, 0, 1]


def run_blender(args, tmp, rest, faces, joints, segments, chain, frames, results):
    """Blender's bone heat weights posed with Tensepose's solved frames; adds its rows to
    results and returns its output (weights_ms, unweighted_vertices)."""
    names = [n for n, _ in joints]
    pos = dict(joints)
    # Blender: one bone per segment, from the joint nearer the chain root (tree order).
    bones, parent_of = [], {}
    order, seen = [chain[0]], {chain[0]}
    adjacency = {n: [] for n in names}
    for a, b in segments:
        adjacency[a].append(b)
        adjacency[b].append(a)
    for n in order:
        for m in adjacency[n]:
            if m not in seen:
                seen.add(m)
                order.append(m)
                parent_of[m] = n
    for child, head in parent_of.items():
        bones.append({"name": head + "-" + child, "head": pos[head], "tail": pos[child], "joint": head})
    spec = {"vertices": rest, "faces": faces, "bones": bones,
            "poses": {p: [matrix_of(frames[p][b["joint"]]) for b in bones] for p in frames}}
    json.dump(spec, open(os.path.join(tmp, "blender_in.json"), "w"))
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "blender_skin.py")
    subprocess.run([args.blender, "-b", "--factory-startup", "--python", script, "--",
                    os.path.join(tmp, "blender_in.json"), os.path.join(tmp, "blender_out.json")],
                   check=True, capture_output=True)
    blender = json.load(open(os.path.join(tmp, "blender_out.json")))
    for p, r in blender["poses"].items():
        results[(p, "blender linear")] = r["linear"]
        results[(p, "blender dq")] = r["dq"]
    return blender


def run_case(args, tmp, name, mesh, joints, segments, chain):
    skeleton = os.path.join(tmp, "skeleton.json")
    json.dump({"joints": [{"id": n, "position": p} for n, p in joints],
               "segments": [list(s) for s in segments]}, open(skeleton, "w"))
    rest_obj = os.path.join(tmp, "rest.obj")
    free = os.path.join(tmp, "free.json")
    json.dump({"joints": []}, open(free, "w"))
    stats = json.loads(subprocess.run(
        [args.tensepose, "deform", mesh, "--skeleton", skeleton, "--pose", free, "-o", rest_obj, "--stats",
         "--smoothing", args.smoothing],
        check=True, capture_output=True, text=True).stdout)
    rest, faces = read_obj(rest_obj)
    used = sorted({v for f in faces for v in f})
    edge_faces = edges(faces)
    pos = dict(joints)
    results, frames = {}, {}
    for pose_name, targets in poses(joints, chain).items():
        doc = os.path.join(tmp, "pose.json")
        json.dump({"joints": [{"id": j, "position": p, "rotation": q} for j, (p, q) in targets.items()]},
                  open(doc, "w"))
        for blend in ("linear", "dq"):
            out, jfile = os.path.join(tmp, "out.obj"), os.path.join(tmp, "joints.json")
            subprocess.run([args.tensepose, "deform", mesh, "--skeleton", skeleton, "--pose", doc, "-o", out,
                            "--blend", blend, "--joints-out", jfile, "--smoothing", args.smoothing],
                           check=True, capture_output=True)
            results[(pose_name, "tensepose " + blend)] = read_obj(out)[0]
            frames[pose_name] = {j["name"]: j for j in json.load(open(jfile))["joints"]}
    methods = ["tensepose linear", "tensepose dq"]
    blender = {"weights_ms": 0, "unweighted_vertices": 0}
    if not args.no_blender:
        blender = run_blender(args, tmp, rest, faces, joints, segments, chain, frames, results)
        methods += ["blender linear", "blender dq"]
    closed = all(len(fs) == 2 for fs in edge_faces.values())
    v0 = volume(rest, faces)
    rows = []
    for pose_name in frames:
        for method in methods:
            moved = results[(pose_name, method)]
            row = {"case": name, "pose": pose_name, "method": method,
                   "volume": (volume(moved, faces) / v0 - 1.0) if closed else None,
                   "folded": folded(rest, moved, faces, edge_faces),
                   "edge_rms": edge_rms(rest, moved, edge_faces),
                   "section": None,
                   "weights_ms": stats["weights_ms"] if method.startswith("tensepose") else blender["weights_ms"]}
            if pose_name.startswith("twist"):
                f = frames[pose_name]
                row["section"] = min_section(rest, moved, used, (pos[chain[0]], pos[chain[2]]),
                                             (f[chain[0]]["position"], f[chain[2]]["position"]))
            rows.append(row)
    if blender["unweighted_vertices"]:
        print("note: %s: Blender left %d vertices without weights" % (name, blender["unweighted_vertices"]),
              file=sys.stderr)
    return rows


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tensepose", required=True)
    parser.add_argument("--blender", default="blender")
    parser.add_argument("--meshes", default=os.path.join(here, "..", "..", "..", "shared", "meshes"))
    parser.add_argument("--only", help="run only the cases whose name starts with this")
    parser.add_argument("--no-blender", action="store_true",
                        help="Tensepose's rows only (Blender's depend only on the solved joint frames)")
    parser.add_argument("--smoothing", default="per-joint", choices=["per-joint", "global"],
                        help="Tensepose's smoothing radius (global: the paper's single Gamma)")
    args = parser.parse_args()
    print("| case | pose | method | volume change | folded faces | edge RMS log | min section (twist) | weights ms |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, mesh, joints, segments, chain, _ in cases(tmp, args.meshes):
            if args.only and not name.startswith(args.only):
                continue
            for r in run_case(args, tmp, name, mesh, joints, segments, chain):
                vol = "-" if r["volume"] is None else "%+.1f%%" % (100 * r["volume"])
                sec = "" if r["section"] is None else "%.2f" % r["section"]
                print("| %s | %s | %s | %s | %d | %.3f | %s | %.0f |" % (
                    r["case"], r["pose"], r["method"], vol, r["folded"], r["edge_rms"], sec, r["weights_ms"]),
                    flush=True)


if __name__ == "__main__":
    main()
