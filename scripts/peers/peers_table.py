#!/usr/bin/env python3
"""Markdown table for scripts/peers/compare-peers.sh from its results.tsv / cross.tsv / lecheck.tsv.

Standard library only. Prints the table and writes it to --out.
"""
import argparse
import math
import os


def read_tsv(path):
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        return [line.rstrip("\n").split("\t") for line in f if line.strip()]


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def g(x, d=4):
    return "n/a" if x is None or not math.isfinite(x) else ("%.*g" % (d, x))


def main():
    ap = argparse.ArgumentParser()
    for k in ("results", "cross", "lecheck", "agreement", "pbrt", "mitsuba-python", "blender", "readme", "scenes", "out"):
        ap.add_argument("--" + k, default="")
    for k in ("pixels", "ref-factor", "res", "spp", "ref-spp", "grid-res", "blender-res", "threads", "have-pbrt",
              "have-mitsuba", "have-cycles"):
        ap.add_argument("--" + k, type=int, default=0)
    a = ap.parse_args()

    rows = []
    for r in read_tsv(a.results):
        scene, rend, tech, spp, wall, own, mse, relmse, mean, ref = r
        wall, own, mse = num(wall), num(own), num(mse)
        rows.append(dict(scene=scene, rend=rend, tech=tech, spp=int(spp), wall=wall, own=own, mse=mse,
                         relmse=num(relmse), mean=num(mean), ref=ref,
                         eff_wall=1.0 / (mse * wall) if mse > 0 and wall > 0 else float("nan"),
                         eff_own=1.0 / (mse * own) if mse > 0 and own > 0 else float("nan")))
    L = []
    L.append("## ember vs peers (scripts/peers/compare-peers.sh)")
    L.append("")
    L.append("%dx%d film, %d spp (references %d spp, each renderer its own), %d^3 grids, %d threads for every "
             "renderer (ember on lavapipe). MSE over all RGB values against the renderer's own reference "
             "(includes the reference's own variance, ~1/%d of the image's); efficiency = 1 / (MSE x time). "
             "wall: the render command (load, parse, compile, render, write); own: the renderer's own render time "
             "(ember --stats-json seconds, pbrt's progress-bar time, Mitsuba mi.render in process)."
             % (a.res, a.res, a.spp, a.ref_spp, a.grid_res, a.threads, max(1, a.ref_spp // max(1, a.spp))))
    L.append("")
    L.append("| scene | renderer | technique | spp | wall s | own s | mean | MSE | relMSE | eff (wall) | eff (own) |")
    L.append("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        L.append("| %s | %s | %s | %d | %s | %s | %s | %s | %s | %s | %s |" % (
            r["scene"], r["rend"], r["tech"], r["spp"], g(r["wall"], 3), g(r["own"], 3), g(r["mean"], 4),
            g(r["mse"], 3), g(r["relmse"], 3), g(r["eff_wall"], 3), g(r["eff_own"], 3)))
    L.append("")
    # Ratios ember / peer per scene.
    ratio_lines = []
    for scene in sorted({r["scene"] for r in rows}):
        peers = [r for r in rows if r["scene"] == scene and r["rend"] != "ember"]
        for p in peers:
            for e in (r for r in rows if r["scene"] == scene and r["rend"] == "ember"):
                # A time below the peer's 0.1 s resolution reads 0: its ratios are "-".
                ratio = lambda k: g(e[k] / p[k], 3) if p[k] else "-"
                ratio_lines.append("| %s | ember %s / %s | %s | %s | %s | %s | %s |" % (
                    scene, e["tech"], p["rend"], ratio("wall"), ratio("own"), ratio("mse"), ratio("eff_wall"),
                    ratio("eff_own")))
    if ratio_lines:
        L.append("Ratios ember / peer (efficiency > 1: ember is better at equal spp):")
        L.append("")
        L.append("| scene | ratio | wall time | own time | MSE | eff (wall) | eff (own) |")
        L.append("|---|---|---:|---:|---:|---:|---:|")
        L.extend(ratio_lines)
        L.append("")
    cross = read_tsv(a.cross)
    if cross:
        L.append("Do the scenes match? ember's reference against the peer's (both long renders):")
        L.append("")
        L.append("| scene | peer | mean ember | mean peer | rel. diff of means | z of the difference "
                 "| RMSE between refs | RMSE expected from noise alone |")
        L.append("|---|---|---:|---:|---:|---:|---:|---:|")
        for scene, peer, eref, pref, me, mp, rmse in cross:
            me, mp, rmse = num(me), num(mp), num(rmse)
            # Noise of each reference: its renderer's MSE at PEERS_SPP over the reference factor (the best
            # ember technique's, as the ember reference uses it).
            ember_best = min((r["mse"] for r in rows if r["scene"] == scene and r["rend"] == "ember"),
                             default=float("nan"))
            peer_mse = next((r["mse"] for r in rows if r["scene"] == scene and r["rend"] == peer), float("nan"))
            expect = math.sqrt((ember_best + peer_mse) / max(1, a.ref_factor))
            # z: the difference of means over its standard error, with pixels as independent samples
            # (the RGB channels of a grey scene are not independent, so count pixels, not values).
            se = rmse / math.sqrt(a.pixels) if a.pixels else float("nan")
            L.append("| %s | %s | %s | %s | %+.3f%% | %s | %s | %s |" % (
                scene, peer, g(me, 5), g(mp, 5), 100 * (me - mp) / mp if mp else float("nan"),
                g((me - mp) / se, 2) if se > 0 else "n/a", g(rmse, 3), g(expect, 3)))
        L.append("")
        L.append("(RMSE between the references: both references' noise plus any real difference between the "
                 "scenes; 'expected' is sqrt((MSE_ember + MSE_peer) / ref factor) from the MSE column.)")
        L.append("")
    agree = read_tsv(a.agreement)
    if agree:
        L.append("Agreement with the peer (issue 28's measures, ember's reference against the peer's at %d spp each; "
                 "%d^3 explosion, temperature / 1000, volume.convention \"blender\"; targets: fire luminance within 2%%, "
                 "channels within 3%%, 16x16 block means within 3%% RMS; smoke block means within 2%%):" % (a.ref_spp, a.blender_res))
        L.append("")
        L.append("| scene | peer | luminance ember / peer | R | G | B | block RMS (blocks > 10% of mean) | block RMS (all, / mean) |")
        L.append("|---|---|---:|---:|---:|---:|---:|---:|")
        for row in agree:
            scene, peer, lum, r, gg, b, brms, ball, used, nb = row
            L.append("| %s | %s | %s | %s | %s | %s | %.2f%% (%s of %s) | %.2f%% |" % (
                scene, peer, g(num(lum), 5), g(num(r), 5), g(num(gg), 5), g(num(b), 5), 100 * num(brms), used, nb,
                100 * num(ball)))
        L.append("")
        L.append("Both keep the blackbody fit's negative B (below ~1900 K) and G (below ~950 K); what remains is "
                 "ember baking the law per voxel where Cycles applies it to the interpolated temperature, which "
                 "volume.temperature_refine bounds (docs/design.md, \"Conventions\").")
        L.append("")
    L.append("Known differences between the scenes: in `grid` ember interpolates k_e = sigma_a Le per voxel "
             "while pbrt multiplies separately interpolated sigma_a and Lescale (ember is ~0.1% brighter on this "
             "grid; with a constant Le the two agree); pbrt is spectral (4 wavelengths a sample: some colour noise "
             "in a grey scene); Mitsuba uses its independent sampler and Russian roulette from depth 5, pbrt "
             "roulette on low throughput from depth 2, ember from depth 5 (integrator.rr_depth; survival = throughput).")
    L.append("")
    le = read_tsv(a.lecheck)
    if le:
        mean, factor = num(le[0][0]), num(le[0][1])
        chan = le[0][2] if len(le[0]) > 2 and le[0][2] else ""
        L.append("pbrt Le normalisation: a homogeneous slab (sigma_a 1, thickness 1, `rgb Le [1 1 1]`, 1024 spp) "
                 "gives %s against the closed form 1 - e^-1 = 0.63212 of k_e = sigma_a Le with Le = 1: "
                 "factor %s%s, so `Lescale` = ember's Le is passed unscaled." % (
                     g(mean, 5), g(factor, 4), (" (R G B: %s)" % chan) if chan else ""))
        L.append("")
    missing = []
    scenes = a.scenes.split()
    if "grid" in scenes and not a.have_pbrt:
        missing.append("- pbrt-v4 not found at `%s` (see %s, 'Where the peers come from'), or set PBRT." % (a.pbrt, a.readme))
    if "cloud" in scenes and not a.have_mitsuba:
        missing.append("- Mitsuba 3 not usable via `%s` (see %s, 'Where the peers come from'), or set MITSUBA_PYTHON."
                       % (a.mitsuba_python, a.readme))
    if ("fire" in scenes or "smoke" in scenes) and not a.have_cycles:
        missing.append("- Blender (Cycles) not found as `%s`: `apt-get install blender` (Debian 12: 3.4.1), or set BLENDER."
                       % a.blender)
    if missing:
        L.append("Peers missing (their rows are left out):")
        L.append("")
        L.extend(missing)
        L.append("")
    text = "\n".join(L)
    print(text)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
