# Manual check (not CI: Blender is large and slow to start): Blender's glTF importer and its
# Armature modifier pose a Tensepose rig where Tensepose's linear blend puts it.
#
#   blender -b --factory-startup --python bench/rig_blender_check.py -- RIG.glb REST.obj POSED.obj [W.csv]
#
# RIG.glb from `tensepose rig`, REST.obj and POSED.obj from `tensepose deform --blend linear`
# (REST with an empty pose, POSED with the rig's pose), so both are in the mesh's vertex order.
# Blender may renumber vertices on import: each imported vertex is matched to the REST vertex at
# its rest position (a KD-tree; a match farther than 1e-6 of the diagonal is an error), its
# evaluated (skinned) position compared with the same vertex of POSED. Blender is Z-up: the
# importer turns glTF's +Y up into +Z, and the check turns it back. Prints one JSON line:
# vertices compared, the largest and median distance over the bounding-box diagonal; with W.csv
# (`tensepose weights`) the largest also for the vertices the file reproduces exactly (at most 4
# influences) and for the others (rig.h: the smallest influences are cut).
import json
import statistics
import sys

import bpy
import numpy
from mathutils import Vector, kdtree

# Debian 12's Blender 3.4 glTF importer still uses numpy.bool, an alias numpy 1.24 removed
# (the importer fails with "module 'numpy' has no attribute 'bool'"): give the alias back.
if not hasattr(numpy, "bool"):
    numpy.bool = bool


def obj_vertices(path):
    out = []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                x, y, z = map(float, line.split()[1:4])
                out.append(Vector((x, y, z)))
    return out


def to_gltf(v):
    # Blender (x, y, z) = glTF (x, -z, y)
    return Vector((v.x, v.z, -v.y))


def influence_counts(path):
    counts = {}
    with open(path) as f:
        next(f)
        for line in f:
            v = int(line.split(",")[0])
            counts[v] = counts.get(v, 0) + 1
    return counts


def main(rig_path, rest_path, posed_path, weights_path=None):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=rig_path)
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if len(meshes) != 1:
        raise SystemExit(f"expected one mesh object in {rig_path}, found {len(meshes)}")
    obj = meshes[0]
    if not any(m.type == "ARMATURE" for m in obj.modifiers):
        raise SystemExit("the imported mesh has no Armature modifier: the skin was not imported")
    rest = obj_vertices(rest_path)
    posed = obj_vertices(posed_path)
    lo = Vector([min(v[i] for v in rest) for i in range(3)])
    hi = Vector([max(v[i] for v in rest) for i in range(3)])
    diagonal = (hi - lo).length
    tree = kdtree.KDTree(len(rest))
    for i, v in enumerate(rest):
        tree.insert(v, i)
    tree.balance()

    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph).to_mesh()
    world = obj.matrix_world
    errors = []
    indices = []
    for v_rest, v_posed in zip(obj.data.vertices, evaluated.vertices):
        co, index, distance = tree.find(to_gltf(world @ v_rest.co))
        if distance > 1e-6 * diagonal:
            raise SystemExit(f"an imported vertex is {distance} from every rest vertex")
        errors.append((to_gltf(world @ v_posed.co) - posed[index]).length / diagonal)
        indices.append(index)
    split = {}
    if weights_path:
        counts = influence_counts(weights_path)
        few = [e for e, i in zip(errors, indices) if counts.get(i, 0) <= 4]
        many = [e for e, i in zip(errors, indices) if counts.get(i, 0) > 4]
        split = {"max_error_at_most_4_influences": max(few, default=0.0),
                 "max_error_more_than_4_influences": max(many, default=0.0),
                 "vertices_more_than_4_influences": len(many)}
    print(json.dumps({
        "rig": rig_path,
        "blender": bpy.app.version_string,
        "vertices_compared": len(errors),
        "vertices_in_obj": len(rest),
        "max_error_over_diagonal": max(errors),
        "median_error_over_diagonal": statistics.median(errors),
        "vertices_over_1e-5_diagonal": sum(1 for e in errors if e > 1e-5),
        **split,
    }))


if __name__ == "__main__":
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(args) not in (3, 4):
        raise SystemExit("usage: blender -b --factory-startup --python rig_blender_check.py -- "
                         "RIG.glb REST.obj POSED.obj [W.csv]")
    main(*args)
