#!/usr/bin/python3
"""Operating points of a `dirtflow eval` output folder: for each graph and T_d (T_c 25 and 50 %),
IPA recall/precision (all scenes) and the items found and false alarms per m^2.

usage: operating_points.py EVAL_OUT_DIR
"""
import csv, sys
# operating points: for each graph, T_d and T_c: items found, FA/m2, IPA R/P
d=sys.argv[1]
obj={}
for r in csv.DictReader(open(d+'/objects.csv')):
    if r['kind']!='all': continue
    obj[(r['graph'],float(r['dirt_threshold']),int(r['cell_threshold']))]=r
for r in csv.DictReader(open(d+'/curves.csv')):
    if r['kind']!='all' or r['metric']!='ipa': continue
    k=(r['graph'],float(r['dirt_threshold']),int(r['cell_threshold']))
    if k[2] not in (25,50) or k not in obj: continue
    o=obj[k]
    print(f"{k[0]:14s} Td {k[1]:<5g} Tc {k[2]:3d}  R {float(r['recall']):.3f} P {float(r['precision']):.3f}  items {float(o['found_fraction']):.3f} FA/m2 {float(o['false_alarms_per_m2']):.3f}")
