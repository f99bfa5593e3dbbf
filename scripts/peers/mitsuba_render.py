#!/usr/bin/env python3
"""Render the peers "cloud" scene with Mitsuba 3 (llvm_ad_rgb, volpath), for scripts/peers/compare-peers.sh.

Run with the Mitsuba venv's Python ($MITSUBA_PYTHON, which sets DRJIT_LIBLLVM_PATH to libLLVM 19):
  mitsuba_render.py CLOUD.npz OUT.exr --spp N [--seed S] [--threads 2]
Reads the sigma_t voxels, world box, albedo, environment, camera and film from CLOUD.npz (written by
peers_scenes.py). Prints one JSON line: {"seconds": render time in process (mi.render + evaluation),
"setup_seconds": scene load, "spp": N}.

Mapping to ember's scene: the medium is a `heterogeneous` one inside a `cube` with a `null` BSDF whose box is
the grid's cell-centred world box (so voxel i's centre is ember's voxel centre); sigma_t is a trilinear
`gridvolume` (clamp wrap; the grid has a zero margin, so it reads 0 at the border as ember does);
albedo constant; isotropic phase; a `constant` emitter for ember's environment.radiance.
Mitsuba's max_depth counts path vertices (1 = only directly visible emitters), so ember's
max_depth = D scattering events is Mitsuba max_depth D + 1.
"""
import argparse
import json
import time

import numpy as np
import drjit as dr
import mitsuba as mi


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("npz")
    ap.add_argument("out")
    ap.add_argument("--spp", type=int, required=True)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--max-depth", type=int, default=None, help="Mitsuba max_depth (default: ember's + 1)")
    a = ap.parse_args()
    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(a.threads)
    z = np.load(a.npz)
    cam = json.loads(str(z["camera"]))
    p0, p1 = np.array(z["p0"], float), np.array(z["p1"], float)
    centre, half = 0.5 * (p0 + p1), 0.5 * (p1 - p0)
    T = mi.ScalarTransform4f
    t0 = time.perf_counter()
    scene = mi.load_dict({
        "type": "scene",
        "integrator": {"type": "volpath",
                       "max_depth": int(a.max_depth if a.max_depth is not None else int(z["max_depth"]) + 1)},
        "sensor": {"type": "perspective", "fov": float(cam["fov_deg"]), "fov_axis": "y",
                   "to_world": T().look_at(origin=cam["position"], target=cam["look_at"], up=cam["up"]),
                   "sampler": {"type": "independent", "sample_count": a.spp, "seed": a.seed},
                   "film": {"type": "hdrfilm", "width": int(z["width"]), "height": int(z["height"]),
                            "pixel_format": "rgb", "rfilter": {"type": "box"}}},
        "emitter": {"type": "constant", "radiance": {"type": "rgb", "value": float(z["env"])}},
        "cloud": {"type": "cube", "bsdf": {"type": "null"},
                  "to_world": T().translate(centre.tolist()).scale(half.tolist()),
                  "interior": {"type": "heterogeneous",
                               "sigma_t": {"type": "gridvolume", "grid": mi.VolumeGrid(np.ascontiguousarray(z["sigma_t"])),
                                           "filter_type": "trilinear", "wrap_mode": "clamp",
                                           "to_world": T().translate(p0.tolist()).scale((p1 - p0).tolist())},
                               "albedo": {"type": "rgb", "value": [float(z["albedo"])] * 3},
                               "scale": 1.0}},
    })
    t1 = time.perf_counter()
    # Mitsuba traces every sample of a render() call as one wavefront; split long references into passes of
    # at most ~8M samples (distinct seeds, equal weights) to bound memory.
    pixels = int(z["width"]) * int(z["height"])
    passes = max(1, -(-a.spp * pixels // (1 << 23)))
    while a.spp % passes:
        passes += 1
    acc = None
    for k in range(passes):
        img = mi.render(scene, spp=a.spp // passes, seed=a.seed * 1000 + k)
        dr.eval(img)
        dr.sync_thread()
        img = np.array(img, dtype=np.float64)
        acc = img if acc is None else acc + img
    t2 = time.perf_counter()
    mi.Bitmap((acc / passes).astype(np.float32)).write(a.out)
    print(json.dumps({"seconds": t2 - t1, "setup_seconds": t1 - t0, "spp": a.spp, "passes": passes}))


if __name__ == "__main__":
    main()
