# Blender as a judge of the rigs skelseg writes (.fbx or .glb).
#
#   blender -b --factory-startup --python scripts/blender_check_rig.py -- FILE EXPECT.json
#
# EXPECT.json (written by the tests), in skelseg's model frame (+Y up, metres):
#   {"bones": [{"name": "pelvis", "parent": null}, ...],
#    "vertices": [[x, y, z], ...],
#    "weights": [{"pelvis": 0.7, "spine": 0.3}, ...],   # per vertex, non-zero only
#    "pose_bone": "spine",                                # the bone to rotate
#    "tolerance_m": 1e-4,
#    "texture": {"width": 64, "height": 64,          # optional: a textured rig
#                "uvs": [[u, v], ...],                 # every corner's UV, glTF's convention
#                "top_left_rgb": [r, g, b]}}           # the image's top-left texel, 0-255
# Checks, after importing FILE into an empty scene with Blender's own importer:
#   1. exactly one armature, its bones named and parented as "bones";
#   2. exactly one mesh, deformed by that armature, with as many vertices as expected;
#   3. upright at true size: every expected vertex, mapped into Blender's frame (+Z up:
#      (x, y, z) -> (x, -z, y), what both importers' axis conversion gives), has an
#      imported vertex within tolerance_m, and the bounding boxes agree;
#   4. the vertex groups carry the expected weights (within 1e-4);
#   5. rotating pose_bone by 40 degrees in pose mode moves each vertex exactly as linear
#      blend skinning predicts: a vertex moves by its weight on the bone and the bone's
#      descendants; a vertex with zero weight there stays in place;
#   6. with "texture": the mesh's UV layer holds exactly the expected UVs (v flipped into
#      Blender's convention), and its material's Principled BSDF takes Base Color from an
#      image texture of that size whose top-left texel has the expected colour. (A .glb
#      holds a vertex per UV on a seam: the expectation lists the file's vertices.)
# Prints one JSON line with the figures; exit code 0 on success, 1 on any failed check
# (the message on stderr says which), 2 on bad arguments.
import json
import math
import os
import sys
import traceback
import warnings

import numpy as np

# Debian's Blender 3.4 glTF importer still uses numpy's removed np.bool alias.
with warnings.catch_warnings():
    warnings.simplefilter("ignore", FutureWarning)  # numpy warns on the lookup itself
    if not hasattr(np, "bool"):
        np.bool = bool

import bpy  # noqa: E402
import mathutils  # noqa: E402


class CheckFailed(Exception):
    pass


def model_to_blender(p):
    x, y, z = p
    return mathutils.Vector((x, -z, y))


def world_vertices(obj):
    """Vertex positions of obj after its modifiers (the armature), in world space."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    out = [evaluated.matrix_world @ v.co for v in mesh.vertices]
    evaluated.to_mesh_clear()
    return out


def check(path, expect):
    tol = float(expect.get("tolerance_m", 1e-4))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".fbx":
        result = bpy.ops.import_scene.fbx(filepath=path)
    elif ext in (".glb", ".gltf"):
        result = bpy.ops.import_scene.gltf(filepath=path)
    else:
        raise CheckFailed(f"{path}: not an .fbx or .glb")
    if "FINISHED" not in result:
        raise CheckFailed(f"{path}: import returned {result}")

    # 1. One armature with the skeleton's bones.
    armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    meshes = [o for o in bpy.data.objects if o.type == "MESH"]
    if len(armatures) != 1:
        raise CheckFailed(f"{len(armatures)} armatures imported, expected 1")
    if len(meshes) != 1:
        raise CheckFailed(f"{len(meshes)} meshes imported, expected 1")
    arm, obj = armatures[0], meshes[0]
    have = {b.name: (b.parent.name if b.parent else None) for b in arm.data.bones}
    want = {b["name"]: b["parent"] for b in expect["bones"]}
    if have != want:
        missing = sorted(set(want) - set(have))
        extra = sorted(set(have) - set(want))
        wrong = sorted(n for n in set(have) & set(want) if have[n] != want[n])
        raise CheckFailed(f"bones differ: missing {missing}, extra {extra}, wrong parent "
                          f"{[(n, have[n], want[n]) for n in wrong]}")

    # 2. One mesh deformed by it.
    mods = [m for m in obj.modifiers if m.type == "ARMATURE" and m.object == arm]
    if len(mods) != 1:
        raise CheckFailed(f"mesh {obj.name} has {len(mods)} armature modifiers on {arm.name}")
    expected = [model_to_blender(p) for p in expect["vertices"]]
    rest = world_vertices(obj)
    texture = expect.get("texture")
    if len(rest) != len(expected):
        raise CheckFailed(f"{len(rest)} vertices imported, expected {len(expected)}")

    # 3. Upright at true size: match every vertex by position. Both importers keep the
    # file's vertex order; when they do, vertex i must sit at expected i (this also covers
    # meshes with coincident vertices, e.g. the two sheets of a cut with no gap).
    in_order = all((rest[i] - mathutils.Vector(p)).length <= float(expect.get("tolerance_m", 1e-4))
                   for i, p in enumerate(expected))
    tree = mathutils.kdtree.KDTree(len(rest))
    for i, p in enumerate(rest):
        tree.insert(p, i)
    tree.balance()
    match = []
    worst = 0.0
    for i, p in enumerate(expected):
        _, j, d = tree.find(p)
        worst = max(worst, d)
        if d > tol:
            raise CheckFailed(f"vertex {i}: nearest imported vertex is {d:.6f} m away "
                              f"(expected at {tuple(round(c, 5) for c in p)} in Blender's frame); "
                              "wrong axes or scale?")
        match.append(j)
    if in_order:
        match = list(range(len(expected)))
    elif len(set(match)) != len(match):
        raise CheckFailed("two expected vertices matched one imported vertex")
    for axis in range(3):
        lo_have = min(p[axis] for p in rest)
        hi_have = max(p[axis] for p in rest)
        lo_want = min(p[axis] for p in expected)
        hi_want = max(p[axis] for p in expected)
        if abs(lo_have - lo_want) > tol or abs(hi_have - hi_want) > tol:
            raise CheckFailed(f"bounding box axis {'XYZ'[axis]}: [{lo_have:.5f}, {hi_have:.5f}] "
                              f"imported, [{lo_want:.5f}, {hi_want:.5f}] expected")

    # 4. Vertex groups carry the weights.
    group_names = {g.index: g.name for g in obj.vertex_groups}
    max_weight_error = 0.0
    for i, j in enumerate(match):
        got = {}
        for g in obj.data.vertices[j].groups:
            if g.weight > 0:
                got[group_names[g.group]] = g.weight
        want_w = expect["weights"][i]
        for name in set(got) | set(want_w):
            e = abs(got.get(name, 0.0) - want_w.get(name, 0.0))
            max_weight_error = max(max_weight_error, e)
            if e > 1e-4:
                raise CheckFailed(f"vertex {i}: weight of {name} is {got.get(name, 0.0):.6f}, "
                                  f"expected {want_w.get(name, 0.0):.6f}")

    # 5. Rotate one bone in pose mode; compare with linear blend skinning.
    bone_name = expect["pose_bone"]
    children = {}
    for b in expect["bones"]:
        children.setdefault(b["parent"], []).append(b["name"])
    moved_by = {bone_name}
    stack = [bone_name]
    while stack:
        for c in children.get(stack.pop(), []):
            moved_by.add(c)
            stack.append(c)
    pose_bone = arm.pose.bones[bone_name]
    head = arm.matrix_world @ pose_bone.bone.head_local
    angle = math.radians(40.0)
    world_motion = (mathutils.Matrix.Translation(head) @ mathutils.Matrix.Rotation(angle, 4, "X")
                    @ mathutils.Matrix.Translation(-head))
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="POSE")
    arm_space = arm.matrix_world.inverted() @ world_motion @ arm.matrix_world
    pose_bone.matrix = arm_space @ pose_bone.matrix
    bpy.context.view_layer.update()
    bpy.ops.object.mode_set(mode="OBJECT")
    posed = world_vertices(obj)

    moved = still = 0
    max_pose_error = 0.0
    for i, j in enumerate(match):
        share = sum(w for name, w in expect["weights"][i].items() if name in moved_by)
        v = rest[j]
        predicted = v + share * ((world_motion @ v) - v)
        e = (posed[j] - predicted).length
        max_pose_error = max(max_pose_error, e)
        if e > 10 * tol:
            raise CheckFailed(f"vertex {i} (weight {share:.4f} on {bone_name} and below) is at "
                              f"{tuple(round(c, 5) for c in posed[j])} after the pose, expected "
                              f"{tuple(round(c, 5) for c in predicted)}")
        displacement = (posed[j] - v).length
        if share == 0:
            still += 1
        elif displacement > tol:
            moved += 1
    if moved == 0 or still == 0:
        raise CheckFailed(f"the pose test needs moving and still vertices: {moved} moved, "
                          f"{still} still")
    textured = check_texture(obj, texture) if texture is not None else None
    return {"file": path, "vertices": len(rest), "bones": len(have), "texture": textured,
            "max_position_error_m": worst, "max_weight_error": max_weight_error,
            "max_pose_error_m": max_pose_error, "moved": moved, "still": still}


def check_texture(obj, texture):
    mesh = obj.data
    if not mesh.uv_layers:
        raise CheckFailed("the textured mesh was imported without a UV layer")
    layer = mesh.uv_layers.active or mesh.uv_layers[0]
    have = [(d.uv[0], d.uv[1]) for d in layer.data]
    want = [(u, 1.0 - v) for u, v in texture["uvs"]]

    def tree_of(points):
        tree = mathutils.kdtree.KDTree(len(points))
        for i, (u, v) in enumerate(points):
            tree.insert((u, v, 0.0), i)
        tree.balance()
        return tree

    # Within 1e-3 both ways (glTF stores UVs in steps of 1/65535).
    for name, points, other in (("imported", have, tree_of(want)), ("expected", want, tree_of(have))):
        for u, v in points:
            if other.find((u, v, 0.0))[2] > 1e-3:
                raise CheckFailed(f"{name} UV ({u:.4f}, {v:.4f}) has no counterpart (Blender's v runs up)")
    if not obj.material_slots or obj.material_slots[0].material is None:
        raise CheckFailed("the textured mesh has no material")
    material = obj.material_slots[0].material
    if not material.use_nodes:
        raise CheckFailed(f"material {material.name} uses no nodes")
    bsdf = [n for n in material.node_tree.nodes if n.type == "BSDF_PRINCIPLED"]
    if len(bsdf) != 1:
        raise CheckFailed(f"material {material.name} has {len(bsdf)} Principled BSDFs")
    links = bsdf[0].inputs["Base Color"].links
    if not links or links[0].from_node.type != "TEX_IMAGE":
        source = links[0].from_node.type if links else "nothing"
        raise CheckFailed(f"Base Color comes from {source}, not an image texture")
    image = links[0].from_node.image
    if image is None or tuple(image.size) != (texture["width"], texture["height"]):
        raise CheckFailed(f"the image texture is {None if image is None else tuple(image.size)}, "
                          f"expected {(texture['width'], texture['height'])}")
    w, h = image.size
    pixels = image.pixels[:]  # bottom row first, RGBA floats
    at = ((h - 1) * w) * 4
    rgb = [round(255 * pixels[at + k]) for k in range(3)]
    if any(abs(a - b) > 1 for a, b in zip(rgb, texture["top_left_rgb"])):
        raise CheckFailed(f"the image's top-left texel is {rgb}, expected {texture['top_left_rgb']}")
    return {"uvs": len(set(have)), "image": [w, h], "material": material.name}


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 2:
        print("usage: blender -b --factory-startup --python blender_check_rig.py -- FILE EXPECT.json",
              file=sys.stderr)
        return 2
    path, expect_path = argv
    try:
        with open(expect_path) as f:
            expect = json.load(f)
        summary = check(os.path.abspath(path), expect)
    except CheckFailed as e:
        print(f"blender_check_rig: {path}: FAILED: {e}", file=sys.stderr)
        return 1
    except Exception:  # an importer crash is a failed check too
        traceback.print_exc()
        print(f"blender_check_rig: {path}: FAILED: exception (above)", file=sys.stderr)
        return 1
    print("blender_check_rig: " + json.dumps(summary))
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # Blender would otherwise carry on and exit 0 whatever the script returned.
    os._exit(code)
