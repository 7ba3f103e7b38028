#!/usr/bin/env bash
# Test of bench/blender_bone_heat.py (Blender's bone heat as the rig-quality peer).
#
#   bash bench/test_blender_bone_heat.sh [--timing]
#
# Makes its own inputs with /usr/bin/python3 + numpy in a temporary directory, in skelseg's
# model frame (+Y up, metres): a closed capsule bent at its middle (two straight segments
# of 0.05 m along +X, the second turned 30 degrees towards +Y, radius 0.01 m, hemispherical
# caps, 1984 triangles) as binary and ASCII PLY, and the 3-node skeleton a -> b -> c along
# its axis. Runs the script under Blender and checks:
#   1. binary PLY, default --scale 10: exit 0, one weight list per vertex, each summing to
#      1, only nodes a and b (the leaf c never gets weight), every vertex in the first 0.02 m
#      (and a's cap) dominated by a, every vertex in the last 0.03 m before c by b, a blend
#      of both around b; no heat failure, no unweighted vertex;
#   2. the ASCII PLY gives the same weights;
#   3. a branching skeleton (root at b with two children, so two bones leave the root and
#      neither has a parent bone): bone weights land on the bones' parent nodes;
#   4. heat failure is detected: a 10x smaller capsule (radius 1 mm) with a boneless twin
#      beside it, at --scale 1, makes Blender report "failed to find solution"; the script
#      records failed_bones_warning = true, still writes the weights and exits 0;
#   5. a nonexistent mesh or skeleton file: exit 2, the message names the file; a missing
#      --out: exit 2.
# --timing also times the heat on a finer capsule (20160 triangles, 10082 vertices).
# Prints PASS/FAIL per check; exit code 0 when all pass, 1 otherwise, 77 (skipped, CTest's
# SKIP_RETURN_CODE) when there is no Blender to run.
set -u
here="$(cd "$(dirname "$0")" && pwd)"
script="$here/blender_bone_heat.py"
blender="${BLENDER:-/usr/bin/blender}"
py=/usr/bin/python3
timing=0
[ "${1:-}" = "--timing" ] && timing=1

if [ ! -x "$blender" ]; then
  echo "SKIPPED: no Blender at $blender (scripts/install_deps.sh installs Debian's; or set BLENDER)"
  exit 77
fi
work="$(mktemp -d /tmp/test_blender_bone_heat.XXXXXX)"
trap 'rm -rf "$work"' EXIT
failures=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# gen.py OUT_DIR N_THETA N_BODY N_CAP RADIUS SEGMENT [TWIN_OFFSET]: the bent capsule
# (N_THETA vertices a ring, N_BODY rings a segment, N_CAP rings a cap), optionally with a
# boneless copy TWIN_OFFSET metres away along model +Z; writes mesh.ply (binary), mesh_ascii.ply,
# skel.json (a -> b -> c) and skel_branch.json (b -> a, b -> m -> c).
cat > "$work/gen.py" <<'EOF'
import json, math, sys
import numpy as np
out, n_theta, n_body, n_cap = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
r, seg = float(sys.argv[5]), float(sys.argv[6])
twin = float(sys.argv[7]) if len(sys.argv) > 7 else 0.0
bend = math.radians(30)
a, b = np.array([0.0, 0, 0]), np.array([seg, 0, 0])
d1, d2 = np.array([1.0, 0, 0]), np.array([math.cos(bend), math.sin(bend), 0])
c = b + seg * d2
z = np.array([0, 0, 1.0])
n1, n2 = np.cross(z, d1), np.cross(z, d2)
nb = (n1 + n2) / np.linalg.norm(n1 + n2)
th = 2 * math.pi * np.arange(n_theta) / n_theta
cos_t, sin_t = np.cos(th)[:, None], np.sin(th)[:, None]
def ring(q, n, rad):
    return q + rad * (cos_t * n + sin_t * z)
rings = []
for k in range(1, n_cap + 1):  # a's cap, from its pole towards the body
    phi = math.pi / 2 * (n_cap + 1 - k) / (n_cap + 1)
    rings.append(ring(a - r * math.sin(phi) * d1, n1, r * math.cos(phi)))
rings += [ring(a + seg * k / n_body * d1, n1, r) for k in range(n_body)]
rings.append(b + r * (cos_t * nb / math.cos(bend / 2) + sin_t * z))  # mitre ring at b
rings += [ring(b + seg * k / n_body * d2, n2, r) for k in range(1, n_body + 1)]
for k in range(1, n_cap + 1):
    phi = math.pi / 2 * k / (n_cap + 1)
    rings.append(ring(c + r * math.sin(phi) * d2, n2, r * math.cos(phi)))
V = np.array([a - r * d1] + [p for rg in rings for p in rg] + [c + r * d2])
R, last, F = len(rings), len(V) - 1, []
for j in range(n_theta):
    F.append((0, 1 + (j + 1) % n_theta, 1 + j))
for i in range(R - 1):
    for j in range(n_theta):
        p0, p1 = 1 + i * n_theta + j, 1 + i * n_theta + (j + 1) % n_theta
        F += [(p0, p1, p1 + n_theta), (p0, p1 + n_theta, p0 + n_theta)]
base = 1 + (R - 1) * n_theta
for j in range(n_theta):
    F.append((last, base + j, base + (j + 1) % n_theta))
F = np.array(F)
if np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum() < 0:
    F = F[:, [0, 2, 1]]  # outward normals
if twin:
    F = np.vstack([F, F + len(V)])
    V = np.vstack([V, V + twin * z])
V = V.astype("<f4")
hdr = (f"ply\nformat binary_little_endian 1.0\ncomment bent capsule\nelement vertex {len(V)}\n"
       "property float x\nproperty float y\nproperty float z\n"
       f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n")
rec = np.zeros(len(F), dtype=[("n", "u1"), ("v", "<i4", (3,))])
rec["n"], rec["v"] = 3, F
with open(f"{out}/mesh.ply", "wb") as f:
    f.write(hdr.encode() + V.tobytes() + rec.tobytes())
with open(f"{out}/mesh_ascii.ply", "w") as f:
    f.write(hdr.replace("binary_little_endian", "ascii"))
    f.writelines("%r %r %r\n" % tuple(map(float, p)) for p in V)
    f.writelines("3 %d %d %d\n" % tuple(t) for t in F)
node = lambda n, p, x: {"name": n, "parent": p, "position": [float(v) for v in x]}
json.dump({"nodes": [node("a", None, a), node("b", "a", b), node("c", "b", c)]},
          open(f"{out}/skel.json", "w"))
json.dump({"nodes": [node("b", None, b), node("a", "b", a), node("m", "b", (b + c) / 2),
                     node("c", "m", c)]}, open(f"{out}/skel_branch.json", "w"))
print(len(V), len(F))
EOF

# check.py CASE DIR WEIGHTS.json [OTHER_WEIGHTS.json]: the checks on one output.
cat > "$work/check.py" <<'EOF'
import json, sys
import numpy as np
case, d, path = sys.argv[1], sys.argv[2], sys.argv[3]
doc = json.load(open(path))
data = open(f"{d}/mesh.ply", "rb").read()
end = data.index(b"end_header\n") + len(b"end_header\n")
n = int(next(l for l in data[:end].decode().splitlines() if l.startswith("element vertex")).split()[2])
V = np.frombuffer(data, "<f4", n * 3, end).reshape(n, 3).astype(float)
P = {x["name"]: np.array(x["position"]) for x in json.load(open(f"{d}/skel.json"))["nodes"]}
problems = []
def need(ok, what):
    if not ok:
        problems.append(what)

# Arc length along a -> b -> c of each vertex's nearest axis point (< 0 on a's cap, > 0.1 on c's).
def arc(p):
    best = None
    for h, t, off, first in ((P["a"], P["b"], 0.0, True), (P["b"], P["c"], np.linalg.norm(P["b"] - P["a"]), False)):
        d_ = t - h; L = np.linalg.norm(d_)
        u = np.dot(p - h, d_) / L ** 2
        u = min(max(u, -np.inf if first else 0.0), 1.0 if first else np.inf)
        e = np.linalg.norm(p - (h + min(max(u, 0), 1) * d_))
        if best is None or e < best[0]:
            best = (e, off + u * L)
    return best[1]
s = np.array([arc(p) for p in V])
W = [dict(w) for w in doc.get("weights", [])]
def node_weight(name):
    return np.array([w.get(name, 0.0) for w in W])

need(doc.get("format") == "skelseg-peer-weights/1", f"format {doc.get('format')!r}")
need(str(doc.get("peer", "")).startswith("blender ") and doc.get("peer", "").endswith(" bone heat"),
     f"peer {doc.get('peer')!r}")
need(doc.get("vertices") == n and len(W) == n, f"{doc.get('vertices')} vertices, {len(W)} weight lists, PLY has {n}")
need(isinstance(doc.get("seconds"), (int, float)) and doc["seconds"] >= 0, "seconds")
if case in ("chain", "branch"):
    need(doc.get("scale") == 10, f"scale {doc.get('scale')}")
    need(doc.get("failed_bones_warning") is False, "failed_bones_warning is not false")
    need(doc.get("unweighted_vertices") == 0, f"{doc.get('unweighted_vertices')} unweighted vertices")
    need(doc.get("bones_without_weights") == [], f"bones without weights {doc.get('bones_without_weights')}")
    sums = np.array([sum(w.values()) for w in W])
    need(len(W) == n and np.all(np.abs(sums - 1) < 1e-5), f"weight sums in [{sums.min():.6f}, {sums.max():.6f}]")
    need(all(all(v > 0 for v in w.values()) for w in W), "non-positive weight listed")
if case == "chain" and len(W) == n:
    names = set().union(*W)
    need(names == {"a", "b"}, f"nodes with weight: {sorted(names)} (expected a, b)")
    wa, wb = node_weight("a"), node_weight("b")
    near_a, near_c = s < 0.02, (s >= 0.07) & (s < 0.1)
    need(near_a.sum() > 100 and wa[near_a].min() >= 0.9, f"near a: min weight of a {wa[near_a].min():.3f}")
    need(near_c.sum() > 100 and wb[near_c].min() >= 0.9, f"before c: min weight of b {wb[near_c].min():.3f}")
    joint = (s >= 0.04) & (s < 0.06)
    blend = joint & (wa > 0.2) & (wb > 0.2)
    need(blend.sum() >= 20, f"only {blend.sum()} vertices near b blend a and b")
    # The weight of a falls along the axis.
    means = [wa[(s >= lo) & (s < lo + 0.01)].mean() for lo in np.arange(0.0, 0.1, 0.01)]
    need(all(x >= y - 0.02 for x, y in zip(means, means[1:])), f"weight of a along the axis {np.round(means, 3)}")
    print(f"  near a: min w(a) {wa[near_a].min():.3f} ({near_a.sum()} vertices); "
          f"before c: min w(b) {wb[near_c].min():.3f} ({near_c.sum()}); blended near b: {blend.sum()}; "
          f"w(a) by 1 cm along the axis {np.round(means, 2).tolist()}")
if case == "branch" and len(W) == n:
    names = set().union(*W)
    need(names == {"b", "m"}, f"nodes with weight: {sorted(names)} (expected b, m)")
    wb, wm = node_weight("b"), node_weight("m")
    need(wb[s < 0.02].min() >= 0.9, f"near a: min weight of b {wb[s < 0.02].min():.3f}")
    need(wm[s >= 0.09].min() >= 0.9, f"near c: min weight of m {wm[s >= 0.09].min():.3f}")
if case == "ascii" and len(W) == n:
    ref = [dict(w) for w in json.load(open(sys.argv[4]))["weights"]]
    diff = max(abs(w.get(k, 0) - r.get(k, 0)) for w, r in zip(W, ref) for k in set(w) | set(r))
    need(diff < 1e-6, f"ASCII and binary weights differ by {diff}")
if case == "failure":
    need(doc.get("failed_bones_warning") is True, "failed_bones_warning is not true")
    need(doc.get("scale") == 1, f"scale {doc.get('scale')}")
    print(f"  failure case: unweighted_vertices {doc.get('unweighted_vertices')} of {n}, "
          f"bones_without_weights {doc.get('bones_without_weights')}, tiny_triangles {doc.get('tiny_triangles')}")
for p in problems:
    print("  " + p)
sys.exit(1 if problems else 0)
EOF

heat() {  # heat LOG ARGS...: run the script, stdout+stderr to LOG, return its exit code
  local log="$1"; shift
  "$blender" -b --factory-startup --python "$script" -- "$@" >"$log" 2>&1
}

mkdir -p "$work/cap" "$work/small" "$work/big"
"$py" "$work/gen.py" "$work/cap" 32 10 5 0.01 0.05 >/dev/null || { echo "FAIL: gen.py"; exit 1; }

# 1. The chain a -> b -> c, binary PLY, default scale.
heat "$work/chain.log" --mesh "$work/cap/mesh.ply" --skeleton "$work/cap/skel.json" --out "$work/chain.json"
rc=$?
if [ $rc -ne 0 ]; then fail "chain: exit $rc"; cat "$work/chain.log"
elif "$py" "$work/check.py" chain "$work/cap" "$work/chain.json"; then pass "chain a->b->c: weights sane"
else fail "chain a->b->c"; fi

# 2. ASCII PLY: same weights.
heat "$work/ascii.log" --mesh "$work/cap/mesh_ascii.ply" --skeleton "$work/cap/skel.json" --out "$work/ascii.json"
rc=$?
if [ $rc -ne 0 ]; then fail "ascii: exit $rc"; cat "$work/ascii.log"
elif "$py" "$work/check.py" ascii "$work/cap" "$work/ascii.json" "$work/chain.json"; then pass "ASCII PLY: same weights as binary"
else fail "ASCII PLY"; fi

# 3. Branching skeleton.
heat "$work/branch.log" --mesh "$work/cap/mesh.ply" --skeleton "$work/cap/skel_branch.json" --out "$work/branch.json"
rc=$?
if [ $rc -ne 0 ]; then fail "branch: exit $rc"; cat "$work/branch.log"
elif "$py" "$work/check.py" branch "$work/cap" "$work/branch.json"; then pass "branching skeleton (two bones leave the root)"
else fail "branching skeleton"; fi

# 4. Heat failure detected and recorded, exit 0.
"$py" "$work/gen.py" "$work/small" 32 10 5 0.001 0.005 0.0025 >/dev/null || { echo "FAIL: gen.py"; exit 1; }
heat "$work/failure.log" --mesh "$work/small/mesh.ply" --skeleton "$work/small/skel.json" --out "$work/failure.json" --scale 1
rc=$?
if [ $rc -ne 0 ]; then fail "failure case: exit $rc"; cat "$work/failure.log"
elif ! grep -q "failed to find solution" "$work/failure.log"; then fail "failure case: Blender's warning not passed on"; cat "$work/failure.log"
elif "$py" "$work/check.py" failure "$work/small" "$work/failure.json"; then pass "heat failure detected (failed_bones_warning true, exit 0)"
else fail "heat failure detection"; fi

# 5. Bad inputs: exit 2, naming the file.
heat "$work/nomesh.log" --mesh "$work/missing.ply" --skeleton "$work/cap/skel.json" --out "$work/x.json"
rc=$?
if [ $rc -eq 2 ] && grep -q "missing.ply" "$work/nomesh.log" && [ ! -e "$work/x.json" ]; then pass "nonexistent mesh: exit 2"
else fail "nonexistent mesh: exit $rc"; cat "$work/nomesh.log"; fi
heat "$work/noskel.log" --mesh "$work/cap/mesh.ply" --skeleton "$work/missing.json" --out "$work/x.json"
rc=$?
if [ $rc -eq 2 ] && grep -q "missing.json" "$work/noskel.log"; then pass "nonexistent skeleton: exit 2"
else fail "nonexistent skeleton: exit $rc"; cat "$work/noskel.log"; fi
heat "$work/noout.log" --mesh "$work/cap/mesh.ply" --skeleton "$work/cap/skel.json"
rc=$?
if [ $rc -eq 2 ]; then pass "missing --out: exit 2"
else fail "missing --out: exit $rc"; cat "$work/noout.log"; fi

if [ $timing -eq 1 ]; then
  "$py" "$work/gen.py" "$work/big" 96 36 16 0.01 0.05 >/dev/null
  start=$(date +%s.%N)
  heat "$work/big.log" --mesh "$work/big/mesh.ply" --skeleton "$work/big/skel.json" --out "$work/big.json"
  rc=$?
  end=$(date +%s.%N)
  if [ $rc -eq 0 ]; then
    "$py" -c 'import json, sys; d = json.load(open(sys.argv[1]))
print("timing: %d vertices, 20160 triangles, 2 bones: heat %.3f s, whole Blender run %.2f s"
      % (d["vertices"], d["seconds"], float(sys.argv[3]) - float(sys.argv[2])))' "$work/big.json" "$start" "$end"
  else fail "timing run: exit $rc"; cat "$work/big.log"; fi
fi

if [ $failures -eq 0 ]; then echo "PASS: test_blender_bone_heat"; exit 0; fi
echo "FAIL: test_blender_bone_heat ($failures failed)"
exit 1
