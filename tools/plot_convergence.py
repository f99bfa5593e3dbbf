#!/usr/bin/env python3
"""Plots of an `ember converge` folder: convergence.png (relMSE and RMSE versus
render time, log-log, one curve per configuration: the mean over repeats at
each checkpoint with the spread of the repeats as error bars) and crops.png
(the equal-time images of repeat 0 next to the reference, full frame and a
magnified centre crop). Uses matplotlib only.

Usage: plot_convergence.py DIR [--baseline LABEL]
"""
import argparse
import csv
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    runs = defaultdict(lambda: defaultdict(list))  # label -> repeat -> rows
    order = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            label = row["config"]
            if label not in order:
                order.append(label)
            runs[label][int(row["repeat"])].append(row)
    return order, runs


def curve(repeats, key):
    """Mean time and mean/min/max of `key` per checkpoint index over repeats."""
    n = min(len(r) for r in repeats.values())
    ts, mean, lo, hi = [], [], [], []
    for i in range(n):
        vals = [float(r[i][key]) for r in repeats.values()]
        times = [float(r[i]["seconds"]) for r in repeats.values()]
        ts.append(sum(times) / len(times))
        m = sum(vals) / len(vals)
        mean.append(m)
        lo.append(m - min(vals))
        hi.append(max(vals) - m)
    return ts, mean, lo, hi


def plot_convergence(folder, order, runs, baseline):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, key, name in ((axes[0], "relmse", "relative MSE"), (axes[1], "rmse", "RMSE")):
        for label in order:
            ts, mean, lo, hi = curve(runs[label], key)
            ok = [i for i in range(len(ts)) if ts[i] > 0 and mean[i] > 0]
            if not ok:
                continue
            ax.errorbar([ts[i] for i in ok], [mean[i] for i in ok],
                        yerr=[[min(lo[i], mean[i] * 0.999) for i in ok], [hi[i] for i in ok]],
                        marker="o", markersize=3, capsize=2, label=label,
                        linewidth=2.0 if label == baseline else 1.2)
        # A guide of the Monte Carlo rate: MSE ~ 1/t (RMSE ~ 1/sqrt(t)).
        xs = [float(r["seconds"]) for lab in order for rep in runs[lab].values() for r in rep if float(r["seconds"]) > 0]
        if xs:
            x0, x1 = min(xs), max(xs)
            ys = [float(r[key]) for lab in order for rep in runs[lab].values() for r in rep if float(r[key]) > 0]
            y0 = max(ys)
            p = 1.0 if key == "relmse" else 0.5
            ax.plot([x0, x1], [y0, y0 * (x0 / x1) ** p], "k:", linewidth=0.8, label=f"slope -{p:g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render time [s]")
        ax.set_ylabel(name)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"error versus time: {os.path.basename(os.path.abspath(folder))}")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "convergence.png"), dpi=110)
    plt.close(fig)


def plot_crops(folder, order):
    images = os.path.join(folder, "images")
    entries = [("reference", os.path.join(images, "reference.png"))]
    entries += [(lab, os.path.join(images, lab.replace("/", "_") + ".png")) for lab in order]
    entries = [(lab, p) for lab, p in entries if os.path.exists(p)]
    if not entries:
        return
    cols = len(entries)
    fig, axes = plt.subplots(2, cols, figsize=(2.6 * cols, 5.4), squeeze=False)
    for j, (lab, p) in enumerate(entries):
        img = mpimg.imread(p)
        h, w = img.shape[0], img.shape[1]
        crop = img[h // 4: h // 4 + max(1, h // 2), w // 4: w // 4 + max(1, w // 2)]
        axes[0][j].imshow(img, interpolation="nearest")
        axes[1][j].imshow(crop, interpolation="nearest")
        axes[0][j].set_title(lab, fontsize=8)
        for ax in (axes[0][j], axes[1][j]):
            ax.set_xticks([])
            ax.set_yticks([])
    axes[1][0].set_ylabel("centre, 2x")
    fig.suptitle("equal render time (repeat 0) next to the reference")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "crops.png"), dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("folder")
    ap.add_argument("--baseline", default="")
    a = ap.parse_args()
    order, runs = load(os.path.join(a.folder, "convergence.csv"))
    if not order:
        sys.exit("no checkpoints in convergence.csv")
    plot_convergence(a.folder, order, runs, a.baseline)
    plot_crops(a.folder, order)


if __name__ == "__main__":
    main()
