#!/usr/bin/env python3
"""Plot of `ember study-1d` as in the seed's supplemental Fig. 1: one row per
1D volume; left its sigma_t and k_e profiles (before scaling), right the RMSE
of each estimator (32 samples) against the total transmittance of the volume.
The profiles are recomputed here from the formulas in src/analysis/study_1d.cpp
for display only; the data come from study_1d.csv.

Usage: plot_study_1d.py DIR
"""
import csv
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PROFILES = {
    "homogeneous": (lambda s: 1.0, lambda s: 1.0),
    "smooth": (lambda s: 0.2 + 1.6 * s * s, lambda s: math.exp(-((s - 0.5) / 0.15) ** 2)),
    "back-lit": (lambda s: 1.0 + 0.8 * math.sin(6 * math.pi * s), lambda s: 1.0 if s > 0.8 else 0.02),
}


def main():
    folder = sys.argv[1]
    data = defaultdict(lambda: defaultdict(list))
    order = []
    with open(os.path.join(folder, "study_1d.csv"), newline="") as f:
        for row in csv.DictReader(f):
            if row["profile"] not in order:
                order.append(row["profile"])
            data[row["profile"]][row["estimator"]].append((float(row["transmittance"]), float(row["rmse"])))
    fig, axes = plt.subplots(len(order), 2, figsize=(10, 3.0 * len(order)), squeeze=False,
                             gridspec_kw={"width_ratios": [1, 2]})
    for i, name in enumerate(order):
        s = [(k + 0.5) / 100 for k in range(100)]
        ax = axes[i][0]
        if name in PROFILES:
            sig, ke = PROFILES[name]
            ax.step(s, [sig(x) for x in s], where="mid", label="sigma_t")
            ax.step(s, [ke(x) for x in s], where="mid", label="k_e")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("depth s")
        ax.legend(fontsize=7)
        ax = axes[i][1]
        for est, pts in data[name].items():
            pts.sort()
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", markersize=3, label=est)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.invert_xaxis()
        ax.set_xlabel("total transmittance")
        ax.set_ylabel("RMSE (exact = 1)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("1D study: RMSE of 32-sample estimates versus transmittance")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "study_1d.png"), dpi=110)


if __name__ == "__main__":
    main()
