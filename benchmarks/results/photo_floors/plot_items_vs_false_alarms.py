#!/usr/bin/python3
"""Items found over false alarms per m^2 of a `dirtflow eval` output folder: one curve per
graph along T_d (each graph at its own T_c), its fixed operating point marked.

usage: plot_items_vs_false_alarms.py EVAL_OUT_DIR OUT.png
"""
import csv
import json
import sys
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

eval_dir, out_png = sys.argv[1], sys.argv[2]
curves = defaultdict(list)  # graph -> [(T_d, false alarms per m^2, items found)]
for row in csv.DictReader(open(eval_dir + "/objects.csv")):
    if row["kind"] != "all":
        continue
    curves[row["graph"]].append((float(row["dirt_threshold"]),
                                 float(row["false_alarms_per_m2"]),
                                 100.0 * float(row["found_fraction"])))
# Each graph's own fixed T_d (its threshold node's value), from eval.json.
fixed_dirt_threshold = {g["graph"]: g["fixed_dirt_threshold"]
                        for g in json.load(open(eval_dir + "/eval.json"))}
fig, ax = plt.subplots(figsize=(7, 5))
for graph, points in curves.items():
    points.sort()
    line, = ax.plot([p[1] for p in points], [p[2] for p in points], marker=".", label=graph)
    fixed = [p for p in points if abs(p[0] - fixed_dirt_threshold.get(graph, 0.15)) < 1e-9]
    if fixed:
        ax.plot(fixed[0][1], fixed[0][2], "o", color=line.get_color(), markersize=8)
ax.set_xscale("symlog", linthresh=0.1)
ax.set_xlabel("false alarms per m$^2$ (symmetric log scale)")
ax.set_ylabel("items found (%)")
ax.set_title("items found over false alarms, along T_d (dot: each graph's own T_d)")
ax.axvline(0.5, color="grey", linestyle=":", linewidth=1)
ax.axhline(90, color="grey", linestyle=":", linewidth=1)
ax.grid(True, alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(out_png, dpi=100)
