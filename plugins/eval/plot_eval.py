#!/usr/bin/python3
"""Plots of a `dirtflow eval` output folder: recall over precision (x precision, y recall),
as in the paper's figures 5 and 6. Reads curves.csv and eval.json, writes plots/*.png:
  <graph>-floors.png      average (all scenes) and one curve per floor, IPA cell metric
  <graph>-groups.png      one curve per dirt group
  <graph>-thresholds.png  the average curve for every dirt threshold T_d
  compare.png             the average curve of every graph (IPA solid, strict dashed)
Each curve runs over T_c = 1 ... 100 %, at the fixed T_d; the operating T_c is marked.
Usage: plot_eval.py OUT_DIR
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(out):
    curves = {}
    with open(os.path.join(out, "curves.csv"), newline="") as f:
        for row in csv.DictReader(f):
            key = (row["graph"], row["kind"], row["key"], row["metric"], float(row["dirt_threshold"]))
            curves.setdefault(key, []).append(
                (int(row["cell_threshold"]), float(row["precision"]), float(row["recall"])))
    with open(os.path.join(out, "eval.json")) as f:
        meta = {g["graph"]: g for g in json.load(f)}
    return curves, meta


def axes(title):
    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=80)
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("precision")
    ax.set_ylabel("recall")
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    return fig, ax


def draw(ax, points, label, tc, **style):
    points = sorted(points)
    ax.plot([p[1] for p in points], [p[2] for p in points], label=label, **style)
    for t, p, r in points:
        if t == tc:
            ax.plot([p], [r], marker="o", color=ax.lines[-1].get_color(), markersize=5)


def save(fig, ax, path):
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(out):
    curves, meta = load(out)
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    for graph, g in meta.items():
        td, tc = float(g["fixed_dirt_threshold"]), int(g["cell_threshold"])
        scenes = {grp["key"]: grp["scenes"] for grp in g["groups"]}
        for kind, name in (("floor", "floors"), ("dirt", "groups")):
            fig, ax = axes(f"{graph}: recall over precision per {kind}, IPA cell metric, "
                           f"T_d = {td:g} (dot: T_c = {tc} %)")
            draw(ax, curves[(graph, "all", "all", "ipa", td)], f"average ({scenes['all']} scenes)", tc,
                 color="black", linewidth=2.2)
            for (gr, k, key, metric, t), pts in sorted(curves.items()):
                if gr == graph and k == kind and metric == "ipa" and t == td:
                    draw(ax, pts, f"{key} ({scenes.get(key, '?')})", tc, linewidth=1.2)
            save(fig, ax, os.path.join(plots, f"{graph}-{name}.png"))
        fig, ax = axes(f"{graph}: average curve per dirt threshold T_d, IPA cell metric")
        for (gr, k, key, metric, t), pts in sorted(curves.items()):
            if gr == graph and k == "all" and metric == "ipa":
                draw(ax, pts, f"T_d = {t:g}", tc, linewidth=2.2 if t == td else 1.0)
        save(fig, ax, os.path.join(plots, f"{graph}-thresholds.png"))
    fig, ax = axes("graphs compared: average over all scenes, fixed T_d (solid IPA, dashed strict)")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (graph, g) in enumerate(meta.items()):
        td, tc = float(g["fixed_dirt_threshold"]), int(g["cell_threshold"])
        c = colours[i % len(colours)]
        draw(ax, curves[(graph, "all", "all", "ipa", td)], f"{graph} (IPA)", tc, color=c, linewidth=2)
        draw(ax, curves[(graph, "all", "all", "strict", td)], f"{graph} (strict)", tc, color=c,
             linewidth=1, linestyle="--")
    save(fig, ax, os.path.join(plots, "compare.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
