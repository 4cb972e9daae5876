# Blender side of the quality benchmark (bench/quality/README.md): bone heat weights and
# armature skinning, linear and "preserve volume" (dual quaternion), on the same joint
# transforms that Tensepose solved.
#
# Run by quality.py as: blender -b --factory-startup --python blender_skin.py -- IN.json OUT.json
# IN.json: {"vertices": [[x,y,z]...], "faces": [[a,b,c]...],
#           "bones": [{"name", "head": [x,y,z], "tail": [x,y,z]}...],
#           "poses": {"pose name": [4x4 row-major world matrix per bone, in bones order]}}
# A bone's matrix is the rigid transform of its head joint (rest world -> posed world).
# Bones have no parents, so each pose bone takes its matrix directly.
# OUT.json: {"weights_ms": t, "poses": {"pose name": {"linear": [[x,y,z]...], "dq": [...]}}}
# Vertex order is the input's: the mesh is built from the lists, never imported from a file.
import json
import sys
import time

import bpy
from mathutils import Matrix, Vector

args = sys.argv[sys.argv.index("--") + 1:]
spec = json.load(open(args[0]))

bpy.ops.wm.read_factory_settings(use_empty=True)
mesh = bpy.data.meshes.new("shape")
mesh.from_pydata([tuple(v) for v in spec["vertices"]], [], [tuple(f) for f in spec["faces"]])
mesh.update()
shape = bpy.data.objects.new("shape", mesh)
bpy.context.scene.collection.objects.link(shape)

armature_data = bpy.data.armatures.new("skeleton")
armature = bpy.data.objects.new("skeleton", armature_data)
bpy.context.scene.collection.objects.link(armature)
bpy.context.view_layer.objects.active = armature
bpy.ops.object.mode_set(mode="EDIT")
for b in spec["bones"]:
    eb = armature_data.edit_bones.new(b["name"])
    eb.head = Vector(b["head"])
    eb.tail = Vector(b["tail"])
bpy.ops.object.mode_set(mode="OBJECT")

# Automatic weights (bone heat): select the mesh, then the armature (active), parent.
bpy.ops.object.select_all(action="DESELECT")
shape.select_set(True)
armature.select_set(True)
bpy.context.view_layer.objects.active = armature
start = time.perf_counter()
bpy.ops.object.parent_set(type="ARMATURE_AUTO")
weights_ms = 1000.0 * (time.perf_counter() - start)
modifier = next(m for m in shape.modifiers if m.type == "ARMATURE")
unweighted = sum(1 for v in mesh.vertices if len(v.groups) == 0)

out = {"weights_ms": weights_ms, "unweighted_vertices": unweighted, "poses": {}}
for name, matrices in spec["poses"].items():
    for b, m in zip(spec["bones"], matrices):
        pb = armature.pose.bones[b["name"]]
        pb.matrix = Matrix([m[0:4], m[4:8], m[8:12], m[12:16]]) @ armature_data.bones[b["name"]].matrix_local
    result = {}
    for mode, preserve in (("linear", False), ("dq", True)):
        modifier.use_deform_preserve_volume = preserve
        bpy.context.view_layer.update()
        depsgraph = bpy.context.evaluated_depsgraph_get()
        evaluated = shape.evaluated_get(depsgraph).to_mesh()
        result[mode] = [list(v.co) for v in evaluated.vertices]
        shape.evaluated_get(depsgraph).to_mesh_clear()
    out["poses"][name] = result
json.dump(out, open(args[1], "w"))
