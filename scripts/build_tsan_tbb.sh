#!/usr/bin/env bash
# Builds an instrumented libtbb for the ThreadSanitizer tests (scripts/test_sanitizers.sh).
#
# Why: Debian's libtbb.so is not built with -fsanitize=thread, so TSan sees neither its task
# hand-offs nor its reuse of task memory across threads and reports false races in every
# parallel_for. This builds the very source of the installed libtbb-dev version (Debian's
# source package onetbb, with Debian's patches) with clang-14 and TBB_SANITIZE=thread; run
# with LD_LIBRARY_PATH pointing at it, every TBB user in the process (ours, OpenVDB's) gets
# it, and TSan checks the TBB-parallel loops (fusion, per-bone fast marching, ...) as well.
#
# In : $1 = a cache directory (default ${XDG_CACHE_HOME:-~/.cache}/skelseg/tbb-tsan).
# Out: prints the directory holding libtbb.so.12; reuses an earlier complete build of the
#      same version. Exit 1 (with the reason on stderr) when the source cannot be had, e.g.
#      no network: the caller then falls back to one CPU and says so.
# The machine's apt configuration is not touched: a private deb-src list and apt state.
set -euo pipefail
version=$(dpkg-query -W -f='${Version}' libtbb-dev)
out="${1:-${XDG_CACHE_HOME:-$HOME/.cache}/skelseg/tbb-tsan}/$version"
if [ -f "$out/complete" ] && [ -e "$out/lib/libtbb.so.12" ]; then echo "$out/lib"; exit 0; fi

rm -rf "$out"
work="$out/work"
mkdir -p "$work/parts" "$work/lists/partial" "$work/archives/partial" "$out/lib"
. /etc/os-release
cat >"$work/parts/debian-src.sources" <<EOF
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: $VERSION_CODENAME $VERSION_CODENAME-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
: >"$work/empty.list"
apt_opts=(-q -o Dir::Etc::SourceParts="$work/parts" -o Dir::Etc::SourceList="$work/empty.list"
  -o Dir::State::Lists="$work/lists" -o Dir::Cache::Archives="$work/archives")
(
  cd "$work"
  apt-get "${apt_opts[@]}" update >"$work/apt.log" 2>&1
  apt-get "${apt_opts[@]}" source --download-only "onetbb=$version" >>"$work/apt.log" 2>&1
  dpkg-source -x ./onetbb_*.dsc src >>"$work/apt.log" 2>&1
) || { echo "build_tsan_tbb: cannot get Debian's onetbb $version source ($work/apt.log)" >&2; exit 1; }

launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
# Only libtbb itself: no tests, no tbbmalloc (we do not link it), no hwloc binding.
cmake -S "$work/src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 "${launcher[@]}" \
  -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBBMALLOC_BUILD=OFF -DTBB_STRICT=OFF >"$work/cmake.log" 2>&1
cmake --build "$work/build" --parallel "$(nproc)" --target tbb >"$work/build.log" 2>&1 ||
  { echo "build_tsan_tbb: the build failed ($work/build.log)" >&2; exit 1; }
cp -a "$work"/build/*/libtbb.so.12* "$out/lib/"
rm -rf "$work"
touch "$out/complete"
echo "$out/lib"
