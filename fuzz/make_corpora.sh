#!/usr/bin/env bash
# Generates the fuzzers' seed corpora into BUILD_DIR/fuzz/generated/<target>/ (not committed;
# fuzz/seeds/ holds the small hand-picked ones that are):
#   - a small synthetic scan (`skelseg synth`): scan.json, annotations.json, and the same scan's
#     poses written as TUM RGB-D and 7-Scenes text files;
#   - a real stage cache from `skelseg run --cache` on that scan: every entry's manifest (with
#     its data when small) and every entry's data with its type;
#   - every file the bad-input tests write (SKELSEG_TEST_INPUTS_DIR, tests/support/testing.cpp),
#     sorted to the target that reads it by its "format" or file name.
# Usage: fuzz/make_corpora.sh BUILD_DIR   (a configured and built tree: skelseg and the tests)
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
work="$build/fuzz/make-corpora"
out="$build/fuzz/generated"
rm -rf "$work" "$out"
mkdir -p "$work" "$out"

"$build/skelseg" synth --out "$work/synth" --cameras 24 --rings 2 --width 160 --height 120 --seed 3 >/dev/null
printf '%s' '{"format": "skelseg-config/1", "fusion": {"volume": {"resolution": 48}}}' >"$work/small.json"
mkdir -p "$work/cache"
"$build/skelseg" run --scan "$work/synth" --annotations "$work/synth/annotations.json" --out "$work/run" \
  --cache "$work/cache" --config "$work/small.json" >/dev/null 2>&1 || echo "make_corpora: the cached run failed; cache seeds will be missing" >&2

# The bad-input tests' own files (only the reader tests: quick, no external tools).
for t in test_read_scan test_read_annotations test_read_job_manifest test_json_reader test_pipeline_cache \
         test_capture test_farm_slurm; do
  if [ -x "$build/$t" ]; then
    SKELSEG_TEST_INPUTS_DIR="$work/test-inputs" "$build/$t" --gtest_filter='-*Slurm*:*Sbatch*:*EndToEnd*' \
      >"$work/$t.log" 2>&1 || echo "make_corpora: $t failed (its inputs are used anyway)" >&2
  fi
done

python3 - "$work" "$out" <<'PY'
import hashlib, json, math, os, re, sys, collections
work, out = sys.argv[1], sys.argv[2]
SEP = b"--8<--\n"
counts = collections.Counter()

def put(target, data):
    d = os.path.join(out, target)
    os.makedirs(d, exist_ok=True)
    name = hashlib.sha1(data).hexdigest()[:16]
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)
    counts[target] += 1

def read(p):
    with open(p, "rb") as f:
        return f.read()

# 1. The synthetic scan and its annotations; its poses as TUM and 7-Scenes text.
synth = os.path.join(work, "synth")
scan = json.loads(read(os.path.join(synth, "scan.json")))
put("fuzz_read_scan", read(os.path.join(synth, "scan.json")))
put("fuzz_read_annotations", read(os.path.join(synth, "annotations.json")))

def quaternion(m):  # row-major 3x3 -> qx qy qz qw
    t = m[0] + m[4] + m[8]
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        return ((m[7] - m[5]) / s, (m[2] - m[6]) / s, (m[3] - m[1]) / s, 0.25 * s)
    if m[0] > m[4] and m[0] > m[8]:
        s = math.sqrt(1.0 + m[0] - m[4] - m[8]) * 2
        return (0.25 * s, (m[1] + m[3]) / s, (m[2] + m[6]) / s, (m[7] - m[5]) / s)
    if m[4] > m[8]:
        s = math.sqrt(1.0 + m[4] - m[0] - m[8]) * 2
        return ((m[1] + m[3]) / s, 0.25 * s, (m[5] + m[7]) / s, (m[2] - m[6]) / s)
    s = math.sqrt(1.0 + m[8] - m[0] - m[4]) * 2
    return ((m[2] + m[6]) / s, (m[5] + m[7]) / s, 0.25 * s, (m[3] - m[1]) / s)

k = scan["depth_intrinsics"]
K = "%g 0 %g\n0 %g %g\n0 0 1\n" % (k["fx"], k["cx"], k["fy"], k["cy"])
frames = scan["frames"][:3]
depth = "# depth maps\n" + "".join("%.6f depth/%s\n" % (1 + 0.1 * i, n) for i, n in enumerate(["1.png", "small.png", "1.png"]))
rgb = "# color images\n" + "".join("%.6f rgb/1.png\n" % (1 + 0.1 * i + 0.005) for i in range(3))
gt = "# timestamp tx ty tz qx qy qz qw\n"
poses = []
for i, f in enumerate(frames):
    m = f["camera_to_world"]
    r = [m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]]
    q = quaternion(r)
    gt += "%.6f %.6f %.6f %.6f %.7f %.7f %.7f %.7f\n" % ((1 + 0.1 * i, m[3], m[7], m[11]) + q)
    poses.append("".join(" ".join("%.7e" % v for v in m[4 * row:4 * row + 4]) + "\n" for row in range(4)))
put("fuzz_read_tum", SEP.join(x.encode() for x in [depth, rgb, gt, K]))
put("fuzz_read_tum", SEP.join(x.encode() for x in [depth, "", gt, ""]))
put("fuzz_read_7scenes", SEP.join(x.encode() for x in [K, poses[0], poses[1]]))
put("fuzz_read_7scenes", SEP.join(x.encode() for x in [K, poses[0], ""]))

# 2. The stage cache of a real run.
objects = os.path.join(work, "cache", "objects")
for root, _, files in os.walk(objects):
    for name in files:
        if not name.endswith(".manifest.json"):
            continue
        manifest = read(os.path.join(root, name))
        data_path = os.path.join(root, name[: -len(".manifest.json")] + ".data")
        data = read(data_path) if os.path.exists(data_path) else b""
        m = json.loads(manifest)
        if len(data) <= 256 * 1024:
            put("fuzz_cache_entry", m["type"].encode() + b"\n" + data)
        else:  # big binary entries: their head (magic, sizes) is what the fuzzer should mutate
            put("fuzz_cache_entry", m["type"].encode() + b"\n" + data[:4096])
        # The fuzz target's entry has its own key: rewrite it so the seed reaches the checks.
        small = data if len(data) <= 16 * 1024 else b"x" * 100
        m["data_size"] = len(small)
        m["key"] = "00112233445566778899aabbccddeeff"  # fuzz_cache_manifest.cpp's key
        put("fuzz_cache_manifest", SEP.join([json.dumps(m).encode(), small, b""]))
for root, _, files in os.walk(os.path.join(work, "cache", "index")):
    for name in files:
        put("fuzz_cache_manifest", SEP.join([b"", b"", read(os.path.join(root, name))]))

# 3. The tests' files.
by_format = {"skelseg-scan/1": "fuzz_read_scan", "skelseg-annotations/1": "fuzz_read_annotations",
             "skelseg-job/1": "fuzz_read_job_manifest", "skelseg-board/1": "fuzz_read_marker_board",
             "skelseg-calibration/1": "fuzz_read_calibration", "skelseg-pose/1": "fuzz_read_model_pose"}
by_name = [(r"scan\.json$", "fuzz_read_scan"), (r"annotations.*\.json$", "fuzz_read_annotations"),
           (r"board.*\.json$", "fuzz_read_marker_board"), (r"calibration.*\.json$", "fuzz_read_calibration"),
           (r"jobs.*\.json$", "fuzz_read_farm_jobs"), (r"incoming%.*\.json$|job\.json$", "fuzz_read_job_manifest")]
folders = collections.defaultdict(dict)
inputs = os.path.join(work, "test-inputs")
for name in sorted(os.listdir(inputs)) if os.path.isdir(inputs) else []:
    data = read(os.path.join(inputs, name))
    path = name.split("__", 1)[1].replace("%", "/")
    base, folder = os.path.basename(path), os.path.dirname(path)
    if base in ("depth.txt", "rgb.txt", "groundtruth.txt", "intrinsics.K.txt", "camera-intrinsics.txt") or \
       base.endswith(".pose.txt"):
        folders[folder][base] = data
        continue
    target = None
    try:
        doc = json.loads(data)
        if isinstance(doc, dict) and doc.get("format") in by_format:
            target = by_format[doc["format"]]
        elif isinstance(doc, list) or (isinstance(doc, dict) and "jobs" in doc):
            target = "fuzz_read_farm_jobs"
    except Exception:
        pass
    if target is None:
        for pattern, t in by_name:
            if re.search(pattern, path):
                target = t
                break
    if target:
        put(target, data)
for folder, files in folders.items():
    if "depth.txt" in files or "groundtruth.txt" in files:
        parts = [files.get("depth.txt", b""), files.get("rgb.txt", b""), files.get("groundtruth.txt", b""),
                 files.get("intrinsics.K.txt", b"")]
        put("fuzz_read_tum", SEP.join(parts))
    else:
        poses = sorted(n for n in files if n.endswith(".pose.txt"))
        k = files.get("camera-intrinsics.txt", files.get("intrinsics.K.txt", b""))
        put("fuzz_read_7scenes", SEP.join([k] + [files[n] for n in poses[:2]]))
for target, n in sorted(counts.items()):
    print("make_corpora: %-24s %d seeds" % (target, n))
PY
