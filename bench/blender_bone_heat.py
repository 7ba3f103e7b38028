# Blender's "Automatic Weights" (bone heat, Baran & Popovic 2007) as the rig-quality peer:
# per-vertex skin weights for a given triangle mesh and skeleton, for skelseg to score
# against artist truth.
#
#   blender -b --factory-startup --python bench/blender_bone_heat.py -- \
#       --mesh IN.ply --skeleton SKEL.json --out WEIGHTS.json [--scale 10]
#
# Inputs, in skelseg's model frame (+Y up, metres):
#   IN.ply     PLY, ascii or binary (little or big endian): "element vertex N" with float
#              (or double) x y z (other vertex properties are skipped), "element face M"
#              with a list property of vertex indices (triangles; polygons are accepted).
#              Read here, not by Blender's PLY importer (which may merge or reorder
#              vertices): vertex i of the output is vertex i of the file.
#   SKEL.json  {"nodes": [{"name": "pelvis", "parent": null, "position": [x, y, z]}, ...]},
#              parents before children.
#   --scale    factor applied to every position before bone heat (default 10). Blender
#              gives a triangle with |cross product| <= FLT_EPSILON (area below ~6e-8 in
#              its units) zero Laplacian weight: on toy-sized meshes in metres the heat
#              then stops diffusing (weights degrade to nearest-bone) and where vertices
#              see no bone the solve fails ("failed to find solution"). Above that size
#              the weights do not depend on the scale.
# What it does: builds the mesh (from_pydata, vertex order kept) and an armature in
# Blender's frame (+Z up: (x, y, z) -> (x, -z, y), times --scale), one bone "p->c" per
# non-root node c with parent p, from p's position (head) to c's (tail), parented to (and
# connected with) the bone ending at p; then parent_set(type='ARMATURE_AUTO').
# Output WEIGHTS.json:
#   {"format": "skelseg-peer-weights/1", "peer": "blender 3.4.1 bone heat",
#    "vertices": N, "scale": 10, "seconds": t_heat,        # wall time of parent_set alone
#    "failed_bones_warning": true|false,  # Blender reported "Bone Heat Weighting: failed
#                                         # to find solution for one or more bones"
#    "unweighted_vertices": K,            # vertices with no non-zero weight
#    "bones_without_weights": ["p->c", ...],   # bones no vertex got weight from
#    "tiny_triangles": T,   # triangles Blender gives zero cotangent weight at this scale
#                           # (|cross| <= FLT_EPSILON); raise --scale if this is not ~0
#    "weights": [[["pelvis", 0.7], ["spine", 0.3]], ...]}  # per vertex, per NODE
# The weight of bone "p->c" belongs to node p (the parent's joint moves the bones that
# leave it); each vertex's node weights are normalised to sum 1, heaviest first; a vertex
# with no weight gets []. Leaf nodes never receive weight.
# How failure is detected: Blender 3.4 issues the heat failure as an operator WARNING
# report, which bpy.ops does not return (it still returns {'FINISHED'}) but prints; the
# script captures file descriptors 1 and 2 around the operator call, searches the text and
# passes it on to stderr. The solver stops at the first bone it fails on, so the bones
# after it get no weight: "bones_without_weights" and "unweighted_vertices" show the damage.
# Exit code 0 on success (a heat failure included: it is recorded, not fatal), 2 on bad
# arguments or an unreadable/invalid input file (the message names the file), 1 on an
# unexpected error (traceback on stderr).
import argparse
import ctypes
import json
import os
import sys
import tempfile
import time
import traceback
import warnings

import numpy as np

# Debian's Blender 3.4 bundles add-ons that still use numpy's removed np.bool alias
# (the glTF one); harmless here, kept so an enabled add-on cannot trip over it.
with warnings.catch_warnings():
    warnings.simplefilter("ignore", FutureWarning)  # numpy warns on the lookup itself
    if not hasattr(np, "bool"):
        np.bool = bool

import bpy  # noqa: E402
import mathutils  # noqa: E402

HEAT_FAILURE = "failed to find solution"
FORMAT = "skelseg-peer-weights/1"


class BadInput(Exception):
    """Bad arguments or an unreadable/invalid input file: exit code 2."""


# ---------------------------------------------------------------------------- PLY reading

_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}


def _ply_type(path, name):
    if name not in _PLY_TYPES:
        raise BadInput(f"{path}: unknown PLY property type {name!r}")
    return _PLY_TYPES[name]


def read_ply(path):
    """(vertices float64 (N, 3), faces list of index tuples) in the file's order."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror}")
    if not data.startswith(b"ply"):
        raise BadInput(f"{path}: not a PLY file (no 'ply' magic)")
    end = data.find(b"end_header")
    if end < 0:
        raise BadInput(f"{path}: PLY header has no end_header")
    body = end + len(b"end_header")
    if data[body:body + 2] == b"\r\n":
        body += 2
    elif data[body:body + 1] in (b"\n", b"\r"):
        body += 1
    fmt = None
    elements = []  # [name, count, [(prop name, dtype) | (prop name, (count dtype, item dtype))]]
    for raw in data[:end].decode("ascii", "replace").splitlines()[1:]:
        words = raw.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "format" and len(words) >= 2:
            fmt = words[1]
        elif words[0] == "element" and len(words) == 3:
            try:
                elements.append([words[1], int(words[2]), []])
            except ValueError:
                raise BadInput(f"{path}: bad PLY header line {raw!r}")
        elif words[0] == "property" and elements:
            if len(words) == 5 and words[1] == "list":
                elements[-1][2].append((words[4], (_ply_type(path, words[2]), _ply_type(path, words[3]))))
            elif len(words) == 3:
                elements[-1][2].append((words[2], _ply_type(path, words[1])))
            else:
                raise BadInput(f"{path}: bad PLY header line {raw!r}")
        else:
            raise BadInput(f"{path}: bad PLY header line {raw!r}")
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise BadInput(f"{path}: unsupported PLY format {fmt!r}")
    names = [e[0] for e in elements]
    if "vertex" not in names or "face" not in names:
        raise BadInput(f"{path}: PLY needs 'element vertex' and 'element face'")
    vprops = [p[0] for p in elements[names.index("vertex")][2]]
    if not all(a in vprops for a in "xyz"):
        raise BadInput(f"{path}: PLY vertices lack x, y or z")

    vertices = faces = None
    if fmt == "ascii":
        tokens = data[body:].split()
        pos = 0
        for name, count, props in elements:
            if all(not isinstance(t, tuple) for _, t in props):
                n = count * len(props)
                if pos + n > len(tokens):
                    raise BadInput(f"{path}: PLY ends inside element {name}")
                table = np.array(tokens[pos:pos + n], dtype=np.float64).reshape(count, len(props))
                pos += n
                if name == "vertex":
                    vertices = table[:, [vprops.index(a) for a in "xyz"]]
                continue
            rows = []
            for _ in range(count):
                row = []
                for _, t in props:
                    if isinstance(t, tuple):
                        k = int(tokens[pos])
                        row.append(tuple(int(x) for x in tokens[pos + 1:pos + 1 + k]))
                        pos += 1 + k
                    else:
                        row.append(float(tokens[pos]))
                        pos += 1
                    if pos > len(tokens):
                        raise BadInput(f"{path}: PLY ends inside element {name}")
                rows.append(row)
            if name == "face":
                faces = _face_lists(path, props, rows)
            if name == "vertex":
                raise BadInput(f"{path}: list properties on PLY vertices are not supported")
    else:
        order = "<" if fmt == "binary_little_endian" else ">"
        pos = body
        for name, count, props in elements:
            if all(not isinstance(t, tuple) for _, t in props):
                dt = np.dtype([(p, order + t) for p, t in props])
                if pos + dt.itemsize * count > len(data):
                    raise BadInput(f"{path}: PLY ends inside element {name}")
                table = np.frombuffer(data, dtype=dt, count=count, offset=pos)
                pos += dt.itemsize * count
                if name == "vertex":
                    vertices = np.stack([table[a].astype(np.float64) for a in "xyz"], axis=1)
                continue
            if name == "vertex":
                raise BadInput(f"{path}: list properties on PLY vertices are not supported")
            if name == "face" and len(props) == 1 and count > 0:
                # Fast path: all triangles.
                ct, it = props[0][1]
                dt = np.dtype([("n", order + ct), ("v", order + it, (3,))])
                if pos + dt.itemsize * count <= len(data):
                    table = np.frombuffer(data, dtype=dt, count=count, offset=pos)
                    if np.all(table["n"] == 3):
                        faces = [tuple(f) for f in table["v"].astype(np.int64).tolist()]
                        pos += dt.itemsize * count
                        continue
            rows = []
            for _ in range(count):
                row = []
                for _, t in props:
                    if isinstance(t, tuple):
                        ct, it = (np.dtype(order + x) for x in t)
                        if pos + ct.itemsize > len(data):
                            raise BadInput(f"{path}: PLY ends inside element {name}")
                        k = int(np.frombuffer(data, dtype=ct, count=1, offset=pos)[0])
                        pos += ct.itemsize
                        if k < 0 or pos + it.itemsize * k > len(data):
                            raise BadInput(f"{path}: PLY ends inside element {name}")
                        row.append(tuple(np.frombuffer(data, dtype=it, count=k, offset=pos).tolist()))
                        pos += it.itemsize * k
                    else:
                        d = np.dtype(order + t)
                        if pos + d.itemsize > len(data):
                            raise BadInput(f"{path}: PLY ends inside element {name}")
                        row.append(float(np.frombuffer(data, dtype=d, count=1, offset=pos)[0]))
                        pos += d.itemsize
                rows.append(row)
            if name == "face":
                faces = _face_lists(path, props, rows)

    n = len(vertices)
    if n == 0 or not faces:
        raise BadInput(f"{path}: PLY has {n} vertices and {len(faces or [])} faces")
    if not np.all(np.isfinite(vertices)):
        raise BadInput(f"{path}: PLY has non-finite vertex coordinates")
    for i, f in enumerate(faces):
        if len(f) < 3 or min(f) < 0 or max(f) >= n:
            raise BadInput(f"{path}: face {i} {f} is not a polygon of vertices 0..{n - 1}")
    return vertices, faces


def _face_lists(path, props, rows):
    lists = [i for i, (_, t) in enumerate(props) if isinstance(t, tuple)]
    named = [i for i in lists if props[i][0] in ("vertex_indices", "vertex_index")]
    k = (named or lists)[0]
    return [r[k] for r in rows]


# ---------------------------------------------------------------------------- skeleton

def read_skeleton(path):
    """[(name, parent name or None, position (3,))], parents before children."""
    try:
        with open(path) as f:
            doc = json.load(f)
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror}")
    except ValueError as e:
        raise BadInput(f"{path}: not JSON: {e}")
    nodes = doc.get("nodes") if isinstance(doc, dict) else None
    if not isinstance(nodes, list) or not nodes:
        raise BadInput(f"{path}: no \"nodes\" list")
    out, seen = [], set()
    for i, node in enumerate(nodes):
        try:
            name, parent = node["name"], node.get("parent")
            position = np.array(node["position"], dtype=np.float64)
        except (KeyError, TypeError, ValueError):
            raise BadInput(f"{path}: node {i} needs \"name\", \"parent\" and \"position\"")
        if not isinstance(name, str) or not name or position.shape != (3,) or \
                not np.all(np.isfinite(position)):
            raise BadInput(f"{path}: node {i} has a bad name or position")
        if name in seen:
            raise BadInput(f"{path}: node name {name!r} used twice")
        if parent is not None and parent not in seen:
            raise BadInput(f"{path}: node {name!r}: parent {parent!r} is not an earlier node")
        seen.add(name)
        out.append((name, parent, position))
    if not any(p is not None for _, p, _ in out):
        raise BadInput(f"{path}: the skeleton has no bones (no node has a parent)")
    return out


# ---------------------------------------------------------------------------- Blender

def to_blender(p, scale):
    """Model frame (+Y up) to Blender's (+Z up): (x, y, z) -> (x, -z, y), times scale."""
    p = np.asarray(p, dtype=np.float64)
    return np.stack([p[..., 0], -p[..., 2], p[..., 1]], axis=-1) * scale


def build_mesh(vertices, faces, scale):
    mesh = bpy.data.meshes.new("scan")
    mesh.from_pydata(to_blender(vertices, scale).tolist(), [], faces)
    # validate() drops broken faces/edges (e.g. repeated indices) but never vertices.
    if mesh.validate(verbose=False, clean_customdata=False):
        print("blender_bone_heat: warning: Mesh.validate() corrected the mesh "
              "(degenerate or duplicate faces)", file=sys.stderr)
    mesh.update()
    if len(mesh.vertices) != len(vertices):
        raise RuntimeError(f"mesh has {len(mesh.vertices)} vertices, file {len(vertices)}")
    obj = bpy.data.objects.new("scan", mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def build_armature(nodes, scale):
    """Armature object and {bone name in Blender: node the bone's weight belongs to}."""
    arm_data = bpy.data.armatures.new("skeleton")
    arm = bpy.data.objects.new("skeleton", arm_data)
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    position = {name: mathutils.Vector(to_blender(p, scale).tolist()) for name, _, p in nodes}
    ending_at = {}  # node name -> edit bone whose tail is that node
    bone_node = {}
    min_length = 1e-4 * scale  # Blender deletes bones shorter than 1e-6 on leaving edit mode
    for name, parent, _ in nodes:
        if parent is None:
            continue
        eb = arm_data.edit_bones.new(f"{parent}->{name}")
        eb.head = position[parent]
        tail = position[name]
        nudged = (tail - eb.head).length < min_length
        if nudged:
            print(f"blender_bone_heat: warning: bone {parent}->{name} has zero length; "
                  f"its tail is moved up by {min_length:g}", file=sys.stderr)
            tail = eb.head + mathutils.Vector((0.0, 0.0, min_length))
        eb.tail = tail
        eb.use_deform = True
        up = ending_at.get(parent)
        if up is not None:
            eb.parent = up
            eb.use_connect = (up.tail - eb.head).length < 1e-9 * max(scale, 1.0)
        ending_at[name] = eb
        bone_node[eb.name] = parent  # eb.name: Blender may have shortened the name
    bpy.ops.object.mode_set(mode="OBJECT")
    if len(arm_data.bones) != len(bone_node):
        raise RuntimeError(f"armature has {len(arm_data.bones)} bones, expected {len(bone_node)}")
    return arm, bone_node


def count_tiny_triangles(verts, faces):
    """Triangles (polygons fanned) whose |cross product| is at most FLT_EPSILON in Blender
    units: Blender's cotangent_tri_weight_v3 gives them zero Laplacian weight, so at too
    small a --scale the heat no longer diffuses across them (weights degrade to
    nearest-bone, and occluded vertices there make the solve fail)."""
    tris = [(f[0], f[k], f[k + 1]) for f in faces for k in range(1, len(f) - 1)]
    t = np.asarray(tris, dtype=np.int64)
    cross = np.cross(verts[t[:, 1]] - verts[t[:, 0]], verts[t[:, 2]] - verts[t[:, 0]])
    return int(np.count_nonzero(np.linalg.norm(cross, axis=1) <= np.finfo(np.float32).eps))


def call_capturing_output(fn):
    """fn()'s result (or exception) and everything written to fds 1 and 2 meanwhile."""
    libc = ctypes.CDLL(None)
    sys.stdout.flush()
    sys.stderr.flush()
    libc.fflush(None)
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 1)
        os.dup2(tmp.fileno(), 2)
        result = error = None
        try:
            result = fn()
        except Exception as e:  # an error report becomes RuntimeError
            error = e
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            libc.fflush(None)
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        tmp.seek(0)
        text = tmp.read().decode("utf-8", "replace")
    return result, error, text


def bone_heat(mesh_path, skeleton_path, out_path, scale):
    out_dir = os.path.dirname(os.path.abspath(out_path))
    if not os.path.isdir(out_dir):
        raise BadInput(f"{out_path}: cannot write: no directory {out_dir}")
    vertices, faces = read_ply(mesh_path)
    nodes = read_skeleton(skeleton_path)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    obj = build_mesh(vertices, faces, scale)
    arm, bone_node = build_armature(nodes, scale)

    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    arm.select_set(True)
    bpy.context.view_layer.objects.active = arm
    t0 = time.perf_counter()
    result, error, text = call_capturing_output(
        lambda: bpy.ops.object.parent_set(type="ARMATURE_AUTO"))
    seconds = time.perf_counter() - t0
    if text:
        sys.stderr.write(text if text.endswith("\n") else text + "\n")
    failed = HEAT_FAILURE in text or (error is not None and HEAT_FAILURE in str(error))
    if error is not None and not failed:
        raise error
    if error is None and "FINISHED" not in result:
        raise RuntimeError(f"parent_set(type='ARMATURE_AUTO') returned {result}")
    if obj.parent != arm or not any(m.type == "ARMATURE" and m.object == arm for m in obj.modifiers):
        raise RuntimeError("parent_set(type='ARMATURE_AUTO') did not parent the mesh")

    group_node = {g.index: bone_node.get(g.name) for g in obj.vertex_groups}
    used_groups = set()
    weights = []
    unweighted = 0
    for v in obj.data.vertices:
        per_node = {}
        for g in v.groups:
            node = group_node.get(g.group)
            if node is not None and g.weight > 0:
                per_node[node] = per_node.get(node, 0.0) + g.weight
                used_groups.add(g.group)
        total = sum(per_node.values())
        if total <= 0:
            unweighted += 1
            weights.append([])
            continue
        weights.append([[n, round(w / total, 7)]
                        for n, w in sorted(per_node.items(), key=lambda kv: (-kv[1], kv[0]))])
    used_bones = {obj.vertex_groups[i].name for i in used_groups}
    tiny = count_tiny_triangles(to_blender(vertices, scale), faces)
    without = [b.name for b in arm.data.bones if b.name not in used_bones]
    doc = {"format": FORMAT,
           "peer": f"blender {bpy.app.version_string} bone heat",
           "vertices": len(weights),
           "scale": scale,
           "seconds": round(seconds, 4),
           "failed_bones_warning": failed,
           "unweighted_vertices": unweighted,
           "bones_without_weights": without,
           "tiny_triangles": tiny,
           "weights": weights}
    # A regular file is written whole or not at all (temporary file + rename); anything
    # else (/dev/stdout, a pipe) is written in place, never replaced.
    atomic = not os.path.exists(out_path) or os.path.isfile(out_path)
    target = out_path + ".tmp" if atomic else out_path
    try:
        with open(target, "w") as f:
            json.dump(doc, f, separators=(",", ":"))
            f.write("\n")
        if atomic:
            os.replace(target, out_path)
    except OSError as e:
        raise BadInput(f"{out_path}: cannot write: {e.strerror}")
    return {k: doc[k] for k in ("peer", "vertices", "scale", "seconds", "failed_bones_warning",
                                "unweighted_vertices", "bones_without_weights", "tiny_triangles")}


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise BadInput(f"{message}\n{self.format_usage().rstrip()}")


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = _Parser(prog="blender -b --factory-startup --python bench/blender_bone_heat.py --",
                     description="Blender bone heat (Automatic Weights) as skin-weight peer.")
    parser.add_argument("--mesh", required=True, help="input PLY, model frame (+Y up, metres)")
    parser.add_argument("--skeleton", required=True, help="skeleton JSON, model frame")
    parser.add_argument("--out", required=True, help="output weights JSON")
    parser.add_argument("--scale", type=float, default=10.0,
                        help="scale applied before bone heat (default 10)")
    try:
        try:
            args = parser.parse_args(argv)
        except SystemExit as e:  # --help
            return 0 if not e.code else 2
        if not (args.scale > 0 and np.isfinite(args.scale)):
            raise BadInput(f"--scale must be positive, not {args.scale}")
        scale = int(args.scale) if args.scale == int(args.scale) else args.scale
        summary = bone_heat(args.mesh, args.skeleton, args.out, scale)
    except BadInput as e:
        print(f"blender_bone_heat: error: {e}", file=sys.stderr)
        return 2
    except Exception:
        traceback.print_exc()
        print("blender_bone_heat: FAILED: exception (above)", file=sys.stderr)
        return 1
    print("blender_bone_heat: " + json.dumps(summary))
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # Blender would otherwise carry on and exit 0 whatever the script returned.
    os._exit(code)
