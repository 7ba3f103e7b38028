#!/usr/bin/env bash
# Builds docker/Dockerfile for real and runs the image on a synthetic scan, without a Docker
# engine: buildah (Debian's package, chroot isolation, vfs storage: no daemon, no user
# namespaces, no cgroups) builds it, and the debian:12 base comes from Debian's own mirror
# through mmdebstrap (no registry is reachable here), tagged as docker.io/library/debian:12
# so the Dockerfile's FROM line is used as written.
#   bash docker/test_image.sh            (as root; installs buildah and mmdebstrap if missing)
# What it checks: the image builds from a clean export of HEAD (git archive: what is
# committed, not the working tree); `skelseg --version` and `skelsegd --help` run in it; a
# synthetic scan written on the host runs through the image's `skelseg run` (a bind mount)
# and through the image's `skelsegd` (a spool job, then SIGTERM), and both give a
# report.json whose stages and .glb/.fbx equal a run of the host's build/skelseg on the
# same scan. Not in CI: a cold image build compiles the project without ccache
# (about 15-25 min on 2 cores). Prints one JSON line of figures; exit code 0 = passed,
# 1 = a check failed, 77 = skipped (not root, or no apt to install the tools).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
export STORAGE_DRIVER=vfs BUILDAH_ISOLATION=chroot
work=${SKELSEG_DOCKER_WORK:-/tmp/skelseg-docker-test}
image=localhost/skelseg:test

if [ "$(id -u)" -ne 0 ]; then echo "docker/test_image.sh: skipped: needs root for buildah's chroot isolation"; exit 77; fi
if ! command -v buildah >/dev/null || ! command -v mmdebstrap >/dev/null; then
  if ! command -v apt-get >/dev/null; then echo "docker/test_image.sh: skipped: no buildah/mmdebstrap and no apt-get"; exit 77; fi
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends buildah mmdebstrap >/dev/null ||
    { echo "docker/test_image.sh: FAILED: cannot install buildah and mmdebstrap"; exit 1; }
fi
fail() { echo "docker/test_image.sh: FAILED: $*"; exit 1; }
# The image is built from HEAD and compared with the host's build of the working tree: they
# must be the same sources.
if [ -n "$(git status --porcelain --untracked-files=no)" ] && [ "${SKELSEG_DOCKER_ALLOW_DIRTY:-0}" != "1" ]; then
  fail "the working tree has uncommitted changes; the image is built from HEAD (commit, or SKELSEG_DOCKER_ALLOW_DIRTY=1)"
fi
host_bin=${SKELSEG_HOST_BINARY:-$repo/build/skelseg}
[ -x "$host_bin" ] || fail "no host build at $host_bin to compare with (build it, or set SKELSEG_HOST_BINARY)"
rm -rf "$work"
mkdir -p "$work"

# 1. The base image, once per machine: Debian 12 minbase with bookworm, -updates and
# -security, as the official debian:12 image has.
t0=$(date +%s)
if ! buildah inspect --type image docker.io/library/debian:12 >/dev/null 2>&1; then
  mmdebstrap --variant=minbase --mode=root bookworm "$work/debian12.tar" \
    "deb http://deb.debian.org/debian bookworm main" \
    "deb http://deb.debian.org/debian bookworm-updates main" \
    "deb http://deb.debian.org/debian-security bookworm-security main" >"$work/mmdebstrap.log" 2>&1 ||
    fail "mmdebstrap did not make the Debian 12 base (log: $work/mmdebstrap.log)"
  c=$(buildah from scratch)
  if ! { tar -C "$(buildah mount "$c")" -xf "$work/debian12.tar" && buildah config --cmd /bin/bash "$c" &&
    buildah commit -q "$c" docker.io/library/debian:12 >/dev/null; }; then
    buildah rm "$c" >/dev/null 2>&1 || true
    fail "the base image could not be imported into buildah"
  fi
  buildah rm "$c" >/dev/null
  rm -f "$work/debian12.tar"
fi
t1=$(date +%s)

# 2. The image, from what is committed.
mkdir -p "$work/context"
git archive HEAD | tar -x -C "$work/context"
buildah bud --pull=never --layers -f docker/Dockerfile -t "$image" "$work/context" >"$work/build.log" 2>&1 || {
  tail -30 "$work/build.log"
  echo "docker/test_image.sh: FAILED: the image did not build (log: $work/build.log)"
  exit 1
}
t2=$(date +%s)

c=$(buildah from "$image")
trap 'buildah rm "$c" >/dev/null 2>&1 || true' EXIT
version=$(buildah run "$c" -- skelseg --version) || fail "skelseg --version does not run in the image"
buildah run "$c" -- skelsegd --help >/dev/null || fail "skelsegd --help does not run in the image"

# 3. The same scan through the image and through the host's build.
[ "$("$host_bin" --version)" = "$version" ] || fail "the host build says '$("$host_bin" --version)', the image '$version'"
"$host_bin" synth --out "$work/data/scan" --seed 3 --cameras 24 >/dev/null 2>&1 || fail "host synth failed"
"$host_bin" run --scan "$work/data/scan" --annotations "$work/data/scan/annotations.json" \
  --out "$work/data/out-host" >"$work/host-run.log" 2>&1 || fail "host run failed (log: $work/host-run.log)"
buildah run -v "$work/data:/data" "$c" -- skelseg run --scan /data/scan --annotations /data/scan/annotations.json \
  --out /data/out-image >"$work/image-run.log" 2>&1 || { tail -20 "$work/image-run.log"; fail "the image's skelseg run failed"; }
# 4. The daemon in the image: one job through a spool, then SIGTERM (which lets a running
# job finish and exits 0). The same outputs again.
mkdir -p "$work/data/spool/incoming"
printf '{"format": "skelseg-job/1", "scan": "/data/scan", "annotations": "/data/scan/annotations.json", "out": "/data/out-daemon"}\n' \
  >"$work/data/spool/incoming/job.json"
buildah run -v "$work/data:/data" "$c" -- timeout 300 sh -c '
  skelsegd --spool /data/spool --workers 1 --log-format json > /data/skelsegd.log 2>&1 & pid=$!
  while [ ! -e /data/spool/done/job/report.json ] && [ ! -e /data/spool/failed/job ]; do sleep 0.2; done
  kill -TERM "$pid"; wait "$pid"' || fail "skelsegd in the image did not end cleanly (log: $work/data/skelsegd.log)"
[ -e "$work/data/spool/done/job/report.json" ] || fail "the spool job failed in the image: $(cat "$work/data/spool/failed/job/error.json" 2>/dev/null)"
t3=$(date +%s)
/usr/bin/python3 - "$work/data" <<'EOF' || fail "the image's outputs differ from the host's"
import json, sys, pathlib
d = pathlib.Path(sys.argv[1])
host = json.loads((d / "out-host/report.json").read_text())
img = json.loads((d / "out-image/report.json").read_text())
# The same stages, items and counts (the counts are results: inliers, voxels, vertices, ...).
names = lambda r: [(s["name"], s.get("item"), s.get("counts")) for s in r["stages"]]
assert names(host) == names(img), ("stages", names(host), names(img))
for key in ("glb", "fbx"):
    a = (d / "out-host" / host["outputs"][key]).read_bytes()
    b = (d / "out-image" / img["outputs"][key]).read_bytes()
    assert a == b, f"{key}: {len(a)} bytes on the host, {len(b)} in the image, not equal"
print("outputs equal:", len(host["stages"]), "stages, glb and fbx byte-identical")
daemon = json.loads((d / "out-daemon/report.json").read_text())
assert names(host) == names(daemon), ("daemon stages", names(host), names(daemon))
for key in ("glb", "fbx"):
    assert (d / "out-host" / host["outputs"][key]).read_bytes() == (d / "out-daemon" / daemon["outputs"][key]).read_bytes(), key
print("the daemon's job in the image: the same stages and bytes")
EOF
size=$(buildah images --format '{{.Size}}' "$image" 2>/dev/null | head -1) || size=unknown
echo "{\"tool\":\"docker/test_image.sh\",\"result\":\"passed\",\"base_s\":$((t1 - t0)),\"build_s\":$((t2 - t1)),\"run_s\":$((t3 - t2)),\"image_version\":\"$version\",\"image_size\":\"$size\"}"
