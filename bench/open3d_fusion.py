#!/usr/bin/python3
"""Peer for the fusion benchmark: Open3D's CPU TSDF integration on a skelseg-scan/1 folder.

In : a scan folder (scan.json + depth/ + color/), the volume (origin, size, resolution) and the
     truncation in voxels, the same numbers the skelseg side uses.
Out: one JSON line on stdout: milliseconds per frame for ScalableTSDFVolume and UniformTSDFVolume,
     integration only (images are decoded before the clock starts), best of --repeat passes.
Runs under Debian's /usr/bin/python3 (python3-open3d).
"""
import argparse
import json
import os
import sys
import time

import numpy as np
import open3d as o3d


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("scan")
    ap.add_argument("--origin", type=float, nargs=3, required=True)
    ap.add_argument("--size", type=float, default=0.25)
    ap.add_argument("--resolution", type=int, default=128)
    ap.add_argument("--truncation-voxels", type=float, default=4.0)
    ap.add_argument("--max-depth", type=float, default=4.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    with open(os.path.join(args.scan, "scan.json")) as f:
        scan = json.load(f)
    di = scan["depth_intrinsics"]
    intr = o3d.camera.PinholeCameraIntrinsic(di["width"], di["height"], di["fx"], di["fy"], di["cx"], di["cy"])
    frames = []
    for fr in scan["frames"]:
        depth = o3d.io.read_image(os.path.join(args.scan, fr["depth"]))
        color = o3d.io.read_image(os.path.join(args.scan, fr["color"]))
        rgbd = o3d.geometry.RGBDImage.create_from_color_and_depth(
            color, depth, depth_scale=scan["depth_scale"], depth_trunc=args.max_depth,
            convert_rgb_to_intensity=False)
        cam_to_world = np.array(fr["camera_to_world"], dtype=np.float64).reshape(4, 4)
        frames.append((rgbd, np.linalg.inv(cam_to_world)))

    voxel = args.size / args.resolution
    trunc = args.truncation_voxels * voxel
    rgb8 = o3d.pipelines.integration.TSDFVolumeColorType.RGB8

    def run(make):
        best = float("inf")
        for _ in range(args.repeat):
            vol = make()
            t0 = time.perf_counter()
            for rgbd, extrinsic in frames:
                vol.integrate(rgbd, intr, extrinsic)
            best = min(best, (time.perf_counter() - t0) * 1000.0 / len(frames))
        return best

    scalable = run(lambda: o3d.pipelines.integration.ScalableTSDFVolume(voxel, trunc, rgb8))
    uniform = run(lambda: o3d.pipelines.integration.UniformTSDFVolume(
        args.size, args.resolution, trunc, rgb8, np.array(args.origin, dtype=np.float64).reshape(3, 1)))
    print(json.dumps({"peer": "open3d " + o3d.__version__, "frames": len(frames),
                      "width": di["width"], "height": di["height"], "resolution": args.resolution,
                      "scalable_ms_per_frame": round(scalable, 3),
                      "uniform_ms_per_frame": round(uniform, 3)}))


if __name__ == "__main__":
    sys.exit(main())
