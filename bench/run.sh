#!/usr/bin/env bash
# Runs the benchmarks: skelseg and its peers side by side on the same inputs, in one
# run, and prints ratios (the machine is shared and noisy: absolute times drift, ratios
# from one run are what we compare). Usage: bash bench/run.sh [fusion] [cleanup] [distance] [mesh] [export] [texture] [rerun] [annotate] [rig]
# Results are printed as JSON lines and a summary; copy the summary into bench/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SKELSEG_BUILD_DIR:-build}
cases=("$@")
totals=()
[ ${#cases[@]} -gt 0 ] || cases=(fusion cleanup distance mesh export texture rerun annotate rig)
bash scripts/install_deps.sh >/dev/null
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --parallel "$(nproc)" >/dev/null
work=$(mktemp -d /tmp/skelseg-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(date -u +%F)"

for c in "${cases[@]}"; do
  case "$c" in
    fusion)
      "$build/skelseg" synth --toy humanoid --seed 7 --cameras 36 --rings 3 --width 640 --height 480 \
        --out "$work/scan" >/dev/null
      for res in 128 256; do
        mine2=$("$build/bench_fuse_scan" "$work/scan" --resolution $res --threads 2)
        mine1=$("$build/bench_fuse_scan" "$work/scan" --resolution $res --threads 1)
        origin=$(echo "$mine2" | /usr/bin/python3 -c 'import json,sys; print(*json.load(sys.stdin)["origin"])')
        peer=$(/usr/bin/python3 bench/open3d_fusion.py "$work/scan" --origin $origin --resolution $res --truncation-voxels 4)
        echo "$mine2"; echo "$mine1"; echo "$peer"
        /usr/bin/python3 - "$mine2" "$mine1" "$peer" <<'PY'
import json, sys
m2, m1, p = (json.loads(a) for a in sys.argv[1:])
fast = min(p["scalable_ms_per_frame"], p["uniform_ms_per_frame"])
print(f"fusion {m2['width']}x{m2['height']} into {m2['resolution']}^3, {m2['frames']} frames: "
      f"skelseg {m2['ms_per_frame']:.2f} ms/frame (2 threads), {m1['ms_per_frame']:.2f} (1 thread); "
      f"Open3D Scalable {p['scalable_ms_per_frame']:.2f}, Uniform {p['uniform_ms_per_frame']:.2f}; "
      f"speed-up vs Open3D's fastest: {fast / m2['ms_per_frame']:.2f}x")
PY
      done
      ;;
    rerun)
      # One-node edit (l_elbow's radius scaled, 5 edits) against a cold run, in process, on the
      # 265k-voxel humanoid (issue 6 item 1: at most 0.1 s and 10% of the cold run), and the
      # I/O floor of the edit's fsynced writes; no peer (the paper's prototype took 10-20 s
      # per edit).
      "$build/bench_rerun_edit" 1.55 2 "$work/rerun"
      ;;
    annotate)
      # The annotate page (issue 25 item 6: the page within 1 s on 48 frames, a radius
      # change's result within 1 s end to end on the 265k-voxel toy), over HTTP against the
      # server in process; no peer.
      "$build/bench_annotate" "$work/annotate" 2
      ;;
    export)
      # Both formats for a 50k-vertex, 18-joint rig; no peer (issue 5 item 7: < 100 ms).
      "$build/bench_export" --repeat 7 --out "$work"
      ;;
    cleanup)
      # No peer does the paper's visibility clean-up; the targets are absolute (issue 3).
      "$build/bench_clean_volume" --repeat 5 --threads 2
      "$build/bench_clean_volume" --repeat 5 --threads 1
      ;;
    distance)
      # The standard humanoid (86.5k solid voxels at 128^3, the paper's Bear_blue size) and a
      # chubby one (girth 1.55: 266k at 128^3, the paper's Bear_white2 size) at 128^3 and 256^3.
      summaries=()
      for case in "1.0 128" "1.55 128" "1.55 256"; do
        read -r girth res <<<"$case"
        dir="$work/fmm-$girth-$res"
        mkdir -p "$dir"
        mine=$("$build/bench_fast_marching" $res 2 3 "$dir" $girth 0.25)
        voxel=$(/usr/bin/python3 -c "print(0.25 / $res)")
        peer=$(/usr/bin/python3 bench/skfmm_peer.py "$dir" $res "$voxel" 2)
        echo "$mine"; echo "$peer"
        summaries+=("$(/usr/bin/python3 - "$mine" "$peer" <<'PY'
import json, sys
m, p = (json.loads(a) for a in sys.argv[1:])
print(f"fast marching {m['resolution']}^3, girth {m['girth']}, {m['solid_voxels']} solid voxels: skelseg "
      f"{m['voxels_per_s_1thread'] / 1e6:.2f} M voxels/s per core, scikit-fmm {p['voxels_per_s'] / 1e6:.2f}: "
      f"{m['voxels_per_s_1thread'] / p['voxels_per_s']:.1f}x; seeds {m['seeds_ms']:.0f} ms, all {m['bones']} "
      f"fields {m['all_fields_ms']:.0f} ms ({m['threads']} threads), assignment {m['assign_ms']:.1f} ms, "
      f"graph cut {m['graph_cut_ms']:.1f} ms ({m['graph_cut_free_voxels']} free voxels), "
      f"cuts {m['cut_ms']:.1f} ms, total {m['segment_ms']:.0f} ms; fields {m['fields_mb']:.1f} MB, "
      f"peak RSS {m['peak_rss_before_fields_mb']:.0f} MB before the fields, {m['peak_rss_mb']:.0f} MB after")
PY
)")
        [ "$girth" = 1.55 ] && totals+=("$(echo "$mine" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["segment_ms"])')")
      done
      printf '%s\n' "${summaries[@]}"
      /usr/bin/python3 -c "import sys; a, b = map(float, sys.argv[1:]); print(f'girth 1.55: 256^3 / 128^3 segmentation time {b / a:.2f}x')" "${totals[@]}"
      ;;
    mesh)
      # Peer: OpenVDB's volumeToMesh (marching cubes, no cuts) on the same field, same run.
      for c in "128 1" "128 1.55" "256 1.55"; do
        set -- $c
        mine=$("$build/bench_mesh_with_cuts" $1 2 5 $2)
        echo "$mine"
        /usr/bin/python3 - "$mine" <<'PY'
import json, sys
m = {}
for line in sys.argv[1].splitlines():
    m.update(json.loads(line))
print(f"mesh with cuts {m['resolution']}^3 girth {m['girth']}, {m['solid_voxels']} solid voxels, {m['cut_pairs']} cut pairs: "
      f"{m['mesh_s'] * 1000:.0f} ms ({m['threads']} threads), {m['mesh_1thread_s'] * 1000:.0f} ms (1 thread), "
      f"{m['triangles']} triangles; OpenVDB volumeToMesh {m['openvdb_volume_to_mesh_s'] * 1000:.0f} ms "
      f"({m['openvdb_quads']} quads): ours / OpenVDB = {m['ours_over_openvdb']:.1f}; "
      f"simplified to {m['simplified_triangles']} triangles in {m['simplify_s'] * 1000:.0f} ms, meshoptimizer alone "
      f"on the whole mesh {m['meshopt_whole_mesh_s'] * 1000:.0f} ms: {m['simplify_over_meshopt']:.2f}x")
PY
      done
      ;;
    texture)
      # The baked texture (issue 24 items 2 and 4) on the 265k-voxel toy's scan (girth 1.55), 36 frames of
      # 640x480: the bake_texture stage's time, the report's photo error of the textured and
      # the vertex-coloured mesh, the file sizes. No peer: none of the rigging peers
      # (Blender, Maya's binding, Pinocchio) makes a texture from an RGB-D scan.
      "$build/skelseg" synth --toy humanoid --seed 7 --girth 1.55 --cameras 36 --rings 3 --width 640 --height 480 \
        --out "$work/tscan" >/dev/null
      "$build/skelseg" --threads 2 run --scan "$work/tscan" --annotations "$work/tscan/annotations.json" \
        --out "$work/tout" 2> "$work/texture.log"
      /usr/bin/python3 - "$work/tout" <<'PY'
import json, os, sys
out = sys.argv[1]
r = json.load(open(os.path.join(out, "report.json")))
st = {s["name"]: s for s in r["stages"]}
t, f, m = st["texture"], st["figures_texture"], st["mesh"]
size = lambda k: os.path.getsize(os.path.join(out, r["outputs"][k])) / 1e6
print(json.dumps({"texture_s": t["wall_s"], "simplify_s": m["wall_s"], "texture": t["counts"], "report": f["counts"],
                  "glb_mb": size("glb"), "fbx_mb": size("fbx"), "html_mb": size("html")}))
print(f"texture: bake {t['wall_s']:.2f} s (2 threads), {t['counts']['charts']} photo charts + "
      f"{t['counts']['fused_charts']} fused, {t['counts']['png_bytes'] / 1e6:.2f} MB PNG; photo error per channel "
      f"{f['counts']['color_error_texture']:.2f} textured vs {f['counts']['color_error_vertex']:.2f} vertex colours "
      f"({f['counts']['frames_measured']} frames); simplify {m['wall_s']:.2f} s; "
      f".glb {size('glb'):.2f} MB, .fbx {size('fbx'):.2f} MB, report.html {size('html'):.2f} MB")
PY
      ;;
    rig)
      # Rig quality on real artist rigs (issue 23 item 2): every case of
      # tests/data/rig_cases/cases.json scanned, rigged by skelseg and by Blender's bone heat
      # (on the fused surface, largest piece, x100: its best setting; x10; and on skelseg's own
      # mesh), all scored against the artist's weights by the same code. Not timed.
      "$build/bench_rig_quality" tests/data/rig_cases/cases.json "$(cd .. && pwd)/shared/external/models" "$work/rig" \
        2> "$work/rig.log"
      cat "$work/rig/rig.jsonl"
      ;;
    *) echo "unknown benchmark case: $c" >&2; exit 2 ;;
  esac
done
