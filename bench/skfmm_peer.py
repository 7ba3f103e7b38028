#!/usr/bin/python3
"""scikit-fmm on the solid bench_fast_marching wrote: the distance from the timed bone's
seeds through the solid (non-solid voxels masked out, i.e. obstacles), first order like
skelseg's, best of `repeats` runs. Prints one JSON line with the throughput and, as a
sanity check, how far skelseg's field is from scikit-fmm's (whose zero level set lies
half a voxel outside the seed voxels, so h/2 is added before comparing).
Usage: /usr/bin/python3 bench/skfmm_peer.py DIR RESOLUTION VOXEL_SIZE [repeats=3] [order=1]"""
import json
import sys
import time

import numpy as np
import skfmm

d, res, h = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
repeats = int(sys.argv[4]) if len(sys.argv) > 4 else 3
order = int(sys.argv[5]) if len(sys.argv) > 5 else 1
shape = (res, res, res)  # (k, j, i): x fastest on disk
solid = np.fromfile(f"{d}/solid.u8", dtype=np.uint8).reshape(shape).astype(bool)
seeds = np.fromfile(f"{d}/seeds.u8", dtype=np.uint8).reshape(shape).astype(bool)
ours = np.fromfile(f"{d}/fmm.f32", dtype=np.float32).reshape(shape)
phi = np.where(seeds, -1.0, 1.0)
phi = np.ma.MaskedArray(phi, mask=~solid)
best = float("inf")
for _ in range(repeats):
    t0 = time.perf_counter()
    dist = skfmm.distance(phi, dx=h, order=order)
    best = min(best, time.perf_counter() - t0)
n = int(solid.sum())
reached = ~np.ma.getmaskarray(dist) & solid
peer = np.ma.getdata(dist)
cmp = reached & ~seeds & np.isfinite(ours)
diff = np.abs(ours[cmp] - (peer[cmp] + h / 2)) / h
print(json.dumps({"tool": "scikit-fmm", "order": order, "resolution": res, "solid_voxels": n,
                  "ms": round(best * 1e3, 2), "voxels_per_s": n / best,
                  "median_diff_voxels": float(np.median(diff)) if diff.size else None,
                  "p99_diff_voxels": float(np.percentile(diff, 99)) if diff.size else None}))
