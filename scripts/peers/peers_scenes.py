#!/usr/bin/env python3
"""Scene builder for scripts/peers/compare-peers.sh (issue 14 item 4, "Peers side by side").

Needs numpy and OpenVDB's Python module (pyopenvdb; Debian: apt-get install python3-openvdb).
Writes, for one film size, into OUTDIR:

  grid/   the "pbrt grid" scene: ember's own `mkvol explosion --res N` VDB plus an "emission" grid
          (= temperature / 3000, a grey per-voxel Le), ember JSON, and a pbrt-v4 scene whose uniformgrid
          carries the same sigma_t (density) and Le (Lescale) voxels at the same world points.
  cloud/  the "cloud" scene: a procedural N^3 cloud (numpy; ember's mkvol has no cloud), ember JSON,
          and cloud.npz (sigma_t voxels + world bounds) for scripts/peers/mitsuba_render.py.
  lecheck/ a homogeneous emissive slab for pbrt (orthographic, albedo 0), to measure the Le normalisation.
  tgrid/  pbrt's temperature convention: the explosion's temperature grid as a uniformgrid `temperature` (Lescale
          ones) for pbrt-v4, and ember's volume.convention "pbrt" (volume.pbrt_medium) on the same VDB.
  blender/ the Cycles scenes: ember's `mkvol explosion --res N` as Blender's fluid cache writes it
          (density, temperature / 1000), and two ember JSONs of volume.convention "blender" with a
          Principled Volume, which scripts/peers/cycles_render.py (run by blender -b) translates:
          fire.json (Color black: no scattering, Blackbody Intensity 1, Temperature 1000 K) and
          smoke.json (the same fire scattering: Color 0.8, fnee).

Alignment: ember samples a VDB trilinearly with voxel centres at integer index coordinates
(world = index-to-world(ijk)); pbrt's uniformgrid and Mitsuba's gridvolume put sample i at the
cell centre p0 + (i + 0.5) (p1 - p0) / n. So for an index box [lo, hi] we pass
p0 = world(lo) - v/2, p1 = world(hi) + v/2; then voxel i's centre is the same world point in all three.
The box is the whole mkvol domain [-N/2, N/2) when the active voxels leave a zero margin of one voxel
inside it (so everyone's "outside reads 0" agrees), else the active box padded by one voxel.
"""
import argparse
import hashlib
import json
import math
import os
import subprocess
import sys

import numpy as np

try:
    import pyopenvdb as vdb
except ImportError:  # the caller checks first; this is the message for direct use
    sys.exit("peers_scenes.py: needs OpenVDB's Python module (apt-get install python3-openvdb)")

# Shared camera for both scenes (ember: vertical fov in degrees, right = forward x up, row 0 at the top).
CAMERA = {"position": [0.0, 0.3, 3.3], "look_at": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0], "fov_deg": 35.0}

GRID = {"sigma_t_scale": 3.0, "albedo": 0.5, "emission_scale": 1.0, "max_depth": 16}
CLOUD = {"sigma_t_scale": 6.0, "albedo": 0.8, "env": 1.0, "max_depth": 16}


def index_box(grids, n):
    """Index box [lo, hi] (inclusive) the peers get: the mkvol domain if it leaves a zero margin."""
    lo = np.array([1 << 30] * 3)
    hi = -lo
    for g in grids:
        if g.activeVoxelCount() == 0:
            continue
        a, b = g.evalActiveVoxelBoundingBox()
        lo = np.minimum(lo, a)
        hi = np.maximum(hi, b)
    dlo, dhi = np.array([-(n // 2)] * 3), np.array([n - n // 2 - 1] * 3)
    if np.all(lo - 1 >= dlo) and np.all(hi + 1 <= dhi):
        return dlo, dhi
    return lo - 1, hi + 1


def dense(grid, lo, hi):
    """Voxels of `grid` over [lo, hi] as a float32 array indexed [x, y, z]."""
    a = np.zeros(tuple(int(x) for x in hi - lo + 1), np.float32)
    grid.copyToArray(a, ijk=tuple(int(x) for x in lo))
    return a


def world_bounds(grid, lo, hi):
    xf = grid.transform
    v = np.array(xf.voxelSize())
    w0 = np.array(xf.indexToWorld(tuple(float(x) for x in lo)))
    w1 = np.array(xf.indexToWorld(tuple(float(x) for x in hi)))
    # Only axis-aligned scale + translate transforms are representable as pbrt p0/p1 bounds.
    wx = np.array(xf.indexToWorld((float(lo[0]) + 1.0, float(lo[1]), float(lo[2])))) - w0
    if abs(wx[1]) > 1e-6 * v[0] or abs(wx[2]) > 1e-6 * v[0]:
        sys.exit("peers_scenes.py: the VDB transform is not axis-aligned; cannot express it as pbrt bounds")
    return w0 - 0.5 * v, w1 + 0.5 * v, v


def fmt_floats(a):
    # pbrt index order (z * ny + y) * nx + x: x fastest, i.e. our [x, y, z] array in Fortran order.
    flat = np.asarray(a, np.float32).ravel(order="F")
    lines = []
    for i in range(0, flat.size, 16):
        lines.append(" ".join("%.7g" % x for x in flat[i:i + 16]))
    return "\n    ".join(lines)


def box_mesh(p0, p1):
    x0, y0, z0 = p0
    x1, y1, z1 = p1
    P = [x0, y0, z0, x1, y0, z0, x1, y1, z0, x0, y1, z0, x0, y0, z1, x1, y0, z1, x1, y1, z1, x0, y1, z1]
    idx = [0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5]
    return ('Shape "trianglemesh" "point3 P" [%s]\n    "integer indices" [%s]\n'
            % (" ".join("%.9g" % x for x in P), " ".join(str(i) for i in idx)))


def pbrt_uniformgrid(f, D, p0, p1, albedo, sigma_t_scale, extra, grids):
    """pbrt's uniformgrid medium "vol" over [p0, p1] (sigma_a 1 - albedo, sigma_s albedo, grey), the float
    grids `grids` (name -> [x, y, z] array, density first), `extra` parameter lines, inside a box."""
    nx, ny, nz = D.shape
    a = albedo
    f.write('MakeNamedMedium "vol" "string type" "uniformgrid"\n'
            '  "integer nx" %d "integer ny" %d "integer nz" %d\n' % (nx, ny, nz) +
            '  "point3 p0" [%.9g %.9g %.9g] "point3 p1" [%.9g %.9g %.9g]\n' % (tuple(p0) + tuple(p1)) +
            '  "rgb sigma_a" [%g %g %g] "rgb sigma_s" [%g %g %g] "float scale" %.9g "float g" 0\n'
            % ((1 - a,) * 3 + (a,) * 3 + (sigma_t_scale,)) + extra)
    for name, grid in grids:
        f.write('  "float %s" [\n    %s ]\n' % (name, fmt_floats(grid)))
    f.write('AttributeBegin\n  Material "interface"\n  MediumInterface "vol" ""\n  ')
    f.write(box_mesh(p0, p1))
    f.write("AttributeEnd\n")


def pbrt_header(width, height, spp, max_depth, out_name):
    c = CAMERA
    # pbrt's LookAt builds a left-handed camera (image x = world -x for this view); Scale -1 1 1 mirrors it
    # to ember's (and Mitsuba's) right-handed orientation. pbrt's fov is that of the shorter image axis.
    return ("Scale -1 1 1\n"
            "LookAt %g %g %g  %g %g %g  %g %g %g\n" % tuple(c["position"] + c["look_at"] + c["up"]) +
            'Camera "perspective" "float fov" %g\n' % c["fov_deg"] +
            'Sampler "zsobol" "integer pixelsamples" %d\n' % spp +
            'Integrator "volpath" "integer maxdepth" %d\n' % max_depth +
            'PixelFilter "box"\n'   # ember: box filter over the pixel (jittered primary rays)
            'Film "rgb" "integer xresolution" %d "integer yresolution" %d "string filename" "%s"\n'
            % (width, height, out_name))


def ember_scene(path, vdb_name, width, height, spp, volume_extra, extra):
    s = {"camera": CAMERA, "film": {"width": width, "height": height},
         "volume": dict({"file": vdb_name, "density_grid": "density", "filter": "trilinear", "storage": "float"},
                        **volume_extra)}
    s.update(extra)
    with open(path, "w") as f:
        json.dump(s, f, indent=2)
        f.write("\n")


def make_grid(ember, out, n, width, height, spp):
    os.makedirs(out, exist_ok=True)
    raw = os.path.join(out, "explosion%d.vdb" % n)
    subprocess.run([ember, "mkvol", "explosion", raw, "--res", str(n)], check=True, stdout=subprocess.DEVNULL)
    grids, _ = vdb.readAll(raw)
    g = {x.name: x for x in grids}
    dens, temp = g["density"], g["temperature"]
    lo, hi = index_box([dens, temp], n)
    D = dense(dens, lo, hi)
    Le = dense(temp, lo, hi) / 3000.0   # a grey per-voxel Le of order 1
    em = vdb.FloatGrid(0.0)
    em.name = "emission"
    em.transform = temp.transform
    em.copyFromArray(Le, ijk=tuple(int(x) for x in lo), tolerance=0.0)
    vdb_name = "grid%d.vdb" % n
    vdb.write(os.path.join(out, vdb_name), grids=[dens, em])
    p0, p1, v = world_bounds(dens, lo, hi)
    G = GRID
    ember_scene(os.path.join(out, "grid.json"), vdb_name, width, height, spp,
                {"sigma_t_scale": G["sigma_t_scale"], "albedo": G["albedo"], "phase_g": 0.0,
                 "emission": {"grid": "emission", "scale": G["emission_scale"], "color": [1, 1, 1],
                              "weighting": "absorption"}},
                {"integrator": {"estimator": "combined", "combined_weight": "residual", "technique": "fnee",
                                "max_depth": G["max_depth"], "spp": spp, "seed": 1}})
    # pbrt: sigma_x(p) = scale * sigma_x * density(p); emission sigma_a(p) * Lescale(p) * Le / Y(Le).
    # rgb Le [1 1 1] is normalised to luminance 1 (the lecheck scene measures the factor), so
    # Lescale = ember's Le = grid * scale.
    a = G["albedo"]
    with open(os.path.join(out, "grid.pbrt"), "w") as f:
        f.write("# ember peers: 'pbrt grid' scene, generated by scripts/peers/peers_scenes.py\n")
        # pbrt's volpath adds medium emission only while depth < maxdepth (cpu/integrators.cpp), so the
        # segment after the last scattering event emits nothing there; ember's max_depth = D scattering events
        # (emission on all D + 1 segments) is pbrt maxdepth D + 1. With no light but the medium, the extra
        # scattering event pbrt then allows contributes nothing (its next-event estimate finds no light).
        f.write(pbrt_header(width, height, spp, G["max_depth"] + 1, "grid-pbrt.exr"))
        f.write("WorldBegin\n")
        pbrt_uniformgrid(f, D, p0, p1, a, G["sigma_t_scale"], '  "rgb Le" [1 1 1]\n',
                         [("density", D), ("Lescale", Le * G["emission_scale"])])
    return {"index_lo": lo.tolist(), "index_hi": hi.tolist(), "p0": p0.tolist(), "p1": p1.tolist(),
            "voxel": float(v[0]), "max_density": float(D.max()), "max_Le": float(Le.max()),
            "hash": content_hash(D, Le, p0, p1, G, CAMERA, [width, height])}


TGRID = {"sigma_t_scale": 3.0, "albedo": 0.5, "max_depth": 16}


def make_tgrid(ember, out, n, width, height, spp):
    """pbrt's temperature convention (issue 28): the `mkvol explosion --res N` temperature grid (0..3000 K) as
    pbrt-v4's uniformgrid `temperature` (with a Lescale grid of ones), against ember's volume.convention "pbrt"
    with the same parameters in volume.pbrt_medium (emission = sigma_a x pbrt's peak-normalised blackbody)."""
    os.makedirs(out, exist_ok=True)
    raw = os.path.join(out, "explosion%d.vdb" % n)
    subprocess.run([ember, "mkvol", "explosion", raw, "--res", str(n), "--no-velocity"], check=True,
                   stdout=subprocess.DEVNULL)
    grids, _ = vdb.readAll(raw)
    g = {x.name: x for x in grids}
    dens, temp = g["density"], g["temperature"]
    lo, hi = index_box([dens, temp], n)
    D, T = dense(dens, lo, hi), dense(temp, lo, hi)
    p0, p1, v = world_bounds(dens, lo, hi)
    G = TGRID
    a = G["albedo"]
    s = {"camera": CAMERA, "film": {"width": width, "height": height},
         "volume": {"file": os.path.basename(raw), "convention": "pbrt", "filter": "trilinear", "storage": "float",
                    "pbrt_medium": {"sigma_a": [1 - a] * 3, "sigma_s": [a] * 3, "scale": G["sigma_t_scale"], "g": 0.0,
                                    "Lescale": 1.0}},
         "integrator": {"estimator": "combined", "combined_weight": "residual", "technique": "fnee",
                        "max_depth": G["max_depth"], "spp": spp, "seed": 1}}
    with open(os.path.join(out, "tgrid.json"), "w") as f:
        json.dump(s, f, indent=2)
        f.write("\n")
    with open(os.path.join(out, "tgrid.pbrt"), "w") as f:
        f.write("# ember peers: 'pbrt temperature grid' scene, generated by scripts/peers/peers_scenes.py\n")
        f.write(pbrt_header(width, height, spp, G["max_depth"] + 1, "tgrid-pbrt.exr"))
        f.write("WorldBegin\n")
        pbrt_uniformgrid(f, D, p0, p1, a, G["sigma_t_scale"], "",
                         [("density", D), ("temperature", T), ("Lescale", np.ones_like(D))])
    return {"hash": content_hash(D, T, p0, p1, G, CAMERA, [width, height])}


BLENDER = {"density": 1.5, "smoke_color": 0.8, "max_depth": 16}


def make_blender(ember, out, n, width, height, spp):
    """Blender's picture: the explosion with a relative temperature, under convention "blender"."""
    os.makedirs(out, exist_ok=True)
    raw = os.path.join(out, "explosion%d.vdb" % n)
    subprocess.run([ember, "mkvol", "explosion", raw, "--res", str(n)], check=True, stdout=subprocess.DEVNULL)
    grids, _ = vdb.readAll(raw)
    g = {x.name: x for x in grids}
    dens, temp = g["density"], g["temperature"]
    rel = temp.deepCopy()
    rel.mapOn(lambda x: x / 1000.0)   # Blender's fluid cache: temperature relative to 1000 K
    vdb_name = "explosion-blender%d.vdb" % n
    vdb.write(os.path.join(out, vdb_name), grids=[dens, rel])
    B = BLENDER
    for name, color, tech in (("fire", 0.0, "pt"), ("smoke", B["smoke_color"], "fnee")):
        s = {"camera": CAMERA, "film": {"width": width, "height": height},
             "volume": {"file": vdb_name, "convention": "blender",
                        "principled_volume": {"color": [color] * 3, "density": B["density"], "blackbody_intensity": 1.0}},
             "integrator": {"technique": tech, "max_depth": B["max_depth"], "spp": spp, "seed": 1}}
        with open(os.path.join(out, name + ".json"), "w") as f:
            json.dump(s, f, indent=2)
            f.write("\n")
    lo, hi = index_box([dens, rel], n)
    return {"hash": content_hash(dense(dens, lo, hi), dense(rel, lo, hi), B, CAMERA, [width, height])}


def content_hash(*parts):
    """Short hash of the voxels and parameters (VDB files carry a random UUID, so hash content, not files)."""
    h = hashlib.sha1()
    for p in parts:
        h.update(np.ascontiguousarray(p).tobytes() if isinstance(p, np.ndarray) else json.dumps(p, sort_keys=True).encode())
    return h.hexdigest()[:10]


def value_noise(shape, cells, rng):
    """Trilinear value noise on a lattice of `cells`^3, sampled at `shape` points over [0, 1)^3."""
    lat = rng.random((cells + 1,) * 3).astype(np.float32)
    axes = [np.linspace(0, cells, s, endpoint=False) for s in shape]
    idx = [np.floor(x).astype(int) for x in axes]
    fr = [x - i for x, i in zip(axes, idx)]
    fr = [f * f * (3 - 2 * f) for f in fr]
    I, J, K = np.meshgrid(*idx, indexing="ij")
    X, Y, Z = np.meshgrid(*fr, indexing="ij")
    out = np.zeros(shape, np.float32)
    for di in (0, 1):
        for dj in (0, 1):
            for dk in (0, 1):
                w = (X if di else 1 - X) * (Y if dj else 1 - Y) * (Z if dk else 1 - Z)
                out += w * lat[I + di, J + dj, K + dk]
    return out


def make_cloud(out, n, width, height, spp, seed=3):
    """A cumulus-like cloud: a few overlapping ellipsoid puffs, eroded by fbm, in ember's mkvol frame
    (voxel 2.4 / n, index domain [-n/2, n/2)), with a zero margin of 2 voxels."""
    os.makedirs(out, exist_ok=True)
    rng = np.random.default_rng(seed)
    v = 2.4 / n
    lo = np.array([-(n // 2)] * 3)
    hi = lo + n - 1
    c = (np.arange(n) + lo[0]) * v
    X, Y, Z = np.meshgrid(c, c, c, indexing="ij")
    puffs = [((0.0, -0.15, 0.0), (0.85, 0.45, 0.6)), ((-0.35, 0.1, 0.1), (0.45, 0.45, 0.4)),
             ((0.3, 0.2, -0.05), (0.5, 0.5, 0.45)), ((0.05, 0.45, 0.05), (0.35, 0.35, 0.35))]
    field = np.full((n,) * 3, -1e9, np.float32)
    for (cx, cy, cz), (rx, ry, rz) in puffs:
        r = np.sqrt(((X - cx) / rx) ** 2 + ((Y - cy) / ry) ** 2 + ((Z - cz) / rz) ** 2)
        field = np.maximum(field, 1.0 - r)
    fbm = sum(value_noise((n,) * 3, 4 << o, rng) * 0.5 ** o for o in range(4)) / 1.875
    d = np.clip((field + 0.35 * (fbm - 0.5)) / 0.15, 0.0, 1.0) * (0.6 + 0.8 * fbm)
    d[:2] = d[-2:] = 0
    d[:, :2] = d[:, -2:] = 0
    d[:, :, :2] = d[:, :, -2:] = 0
    d = d.astype(np.float32)
    g = vdb.FloatGrid(0.0)
    g.name = "density"
    g.gridClass = vdb.GridClass.FOG_VOLUME
    g.transform = vdb.createLinearTransform(voxelSize=v)
    g.copyFromArray(d, ijk=tuple(int(x) for x in lo), tolerance=0.0)
    vdb_name = "cloud%d.vdb" % n
    vdb.write(os.path.join(out, vdb_name), grids=[g])
    p0, p1, _ = world_bounds(g, lo, hi)
    C = CLOUD
    ember_scene(os.path.join(out, "cloud.json"), vdb_name, width, height, spp,
                {"sigma_t_scale": C["sigma_t_scale"], "albedo": C["albedo"], "phase_g": 0.0},
                {"environment": {"radiance": C["env"]},
                 "integrator": {"technique": "nee", "max_depth": C["max_depth"], "spp": spp, "seed": 1}})
    # For Mitsuba: sigma_t voxels (VolumeGrid wants [z, y, x, channel]) and the world box of the cell-centred grid.
    np.savez(os.path.join(out, "cloud.npz"), sigma_t=(d * C["sigma_t_scale"]).transpose(2, 1, 0)[..., None],
             p0=p0, p1=p1, albedo=C["albedo"], env=C["env"], max_depth=C["max_depth"],
             camera=json.dumps(CAMERA), width=width, height=height)
    return {"index_lo": lo.tolist(), "index_hi": hi.tolist(), "p0": p0.tolist(), "p1": p1.tolist(),
            "voxel": v, "max_density": float(d.max()), "active_voxels": int(g.activeVoxelCount()),
            "hash": content_hash(d, p0, p1, C, CAMERA, [width, height])}


def make_lecheck(out):
    """Homogeneous emissive slab for pbrt: sigma_a = 1, sigma_s = 0, thickness 1 along the view, rgb Le [1 1 1].
    Closed form (ember's k_e = sigma_a Le convention): L = Le (1 - exp(-1)) = 0.63212 Le."""
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "slab.pbrt"), "w") as f:
        f.write('LookAt 0 0 5  0 0 0  0 1 0\nCamera "orthographic" "float screenwindow" [-0.25 0.25 -0.25 0.25]\n'
                'Sampler "zsobol" "integer pixelsamples" 1024\nIntegrator "volpath" "integer maxdepth" 1\n'
                'PixelFilter "box"\n'
                'Film "rgb" "integer xresolution" 8 "integer yresolution" 8 "string filename" "slab-pbrt.exr"\n'
                'WorldBegin\n'
                'MakeNamedMedium "slab" "string type" "homogeneous" "rgb sigma_a" [1 1 1] "rgb sigma_s" [0 0 0]\n'
                '  "float scale" 1 "rgb Le" [1 1 1] "float Lescale" 1\n'
                'AttributeBegin\n  Material "interface"\n  MediumInterface "slab" ""\n  ')
        f.write(box_mesh((-1, -1, -0.5), (1, 1, 0.5)))
        f.write("AttributeEnd\n")
    return {"closed_form": 1.0 - math.exp(-1.0)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--ember", required=True)
    ap.add_argument("--grid-res", type=int, default=64)
    ap.add_argument("--blender-res", type=int, default=128)
    ap.add_argument("--width", type=int, default=256)
    ap.add_argument("--height", type=int, default=256)
    ap.add_argument("--spp", type=int, default=64)
    a = ap.parse_args()
    info = {"grid": make_grid(a.ember, os.path.join(a.outdir, "grid"), a.grid_res, a.width, a.height, a.spp),
            "cloud": make_cloud(os.path.join(a.outdir, "cloud"), a.grid_res, a.width, a.height, a.spp),
            "lecheck": make_lecheck(os.path.join(a.outdir, "lecheck")),
            "tgrid": make_tgrid(a.ember, os.path.join(a.outdir, "tgrid"), a.grid_res, a.width, a.height, a.spp),
            "blender": make_blender(a.ember, os.path.join(a.outdir, "blender"), a.blender_res, a.width, a.height, a.spp),
            "camera": CAMERA, "grid_params": GRID, "cloud_params": CLOUD,
            "width": a.width, "height": a.height, "grid_res": a.grid_res}
    with open(os.path.join(a.outdir, "scenes.json"), "w") as f:
        json.dump(info, f, indent=2)
    print(json.dumps(info))


if __name__ == "__main__":
    main()
