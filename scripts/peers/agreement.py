#!/usr/bin/env python3
"""How closely two renders of one scene agree, as issue 28 states its targets: the luminance mean,
the channel means (A / B) and the RMS of the relative differences of 16x16 block means of
luminance (over blocks above a tenth of B's mean, and over all blocks relative to B's mean).

    agreement.py A.exr B.exr [--block 16]   -> one TSV line:
    lum_ratio  r_ratio  g_ratio  b_ratio  block_rms  block_rms_all  blocks_used  blocks

Needs numpy and OpenImageIO's Python module (Debian: python3-openimageio).
"""
import argparse

import numpy as np

REC709_Y = np.array([0.2126, 0.7152, 0.0722])


def read_rgb(path):
    import OpenImageIO as oiio  # here, so agreement() can be used where OpenImageIO is not (Blender's Python)

    buf = oiio.ImageBuf(path)
    if buf.has_error:
        raise SystemExit("agreement.py: %s: %s" % (path, buf.geterror()))
    return buf.get_pixels(oiio.FLOAT)[..., :3].astype(np.float64)


def agreement(a, b, block=16):
    ya, yb = a @ REC709_Y, b @ REC709_Y
    h, w = ya.shape
    hb, wb = h // block, w // block

    def blocks(y):
        return y[:hb * block, :wb * block].reshape(hb, block, wb, block).mean(axis=(1, 3))

    ba, bb = blocks(ya), blocks(yb)
    used = bb > 0.1 * bb.mean()
    rel = (ba[used] - bb[used]) / bb[used]
    return {"lum_ratio": ya.mean() / yb.mean(),
            "channel_ratio": a.mean(axis=(0, 1)) / b.mean(axis=(0, 1)),
            "block_rms": float(np.sqrt(np.mean(rel ** 2))) if used.any() else float("nan"),
            "block_rms_all": float(np.sqrt(np.mean((ba - bb) ** 2)) / bb.mean()),
            "blocks_used": int(used.sum()), "blocks": int(used.size)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--block", type=int, default=16)
    args = ap.parse_args()
    r = agreement(read_rgb(args.a), read_rgb(args.b), args.block)
    c = r["channel_ratio"]
    print("%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%d\t%d" % (r["lum_ratio"], c[0], c[1], c[2], r["block_rms"],
                                                       r["block_rms_all"], r["blocks_used"], r["blocks"]))


if __name__ == "__main__":
    main()
