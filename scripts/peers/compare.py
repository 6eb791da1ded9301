#!/usr/bin/python3
"""Joins our figures (manifest.txt) with the peers' lines and prints one Markdown table per group:
median ms, median translation / rotation error, share within tolerance, ratio ours/peer."""
import sys, statistics as st
from collections import defaultdict

def main(d, peer_files):
    ours = defaultdict(list)
    for line in open(d + "/manifest.txt"):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        ours[f[1]].append((f[0], float(f[15]), float(f[16]), float(f[17])))
    peers = {}
    for label, path in peer_files:
        g = defaultdict(list)
        for line in open(path):
            f = line.split()
            if len(f) == 5:
                g[f[1]].append((f[0], float(f[2]), float(f[3]), float(f[4])))
        peers[label] = g
    tol = {"lidar": (0.05, 0.05)}
    print("| group | method | pairs | median ms | median t err mm | median r err deg | within tol | ms ratio ours/peer | t-err ratio ours/peer |")
    print("|---|---|---|---|---|---|---|---|---|")
    for group, rows in ours.items():
        tt, tr = tol.get(group, (0.02, 0.0174533))
        def stats(rs):
            ms = st.median(r[1] for r in rs)
            te = st.median(r[2] for r in rs)
            re = st.median(r[3] for r in rs)
            ok = sum(1 for r in rs if r[2] <= tt and r[3] <= tr) / len(rs)
            return ms, te, re, ok
        o = stats(rows)
        print(f"| {group} | tofslam | {len(rows)} | {o[0]:.3f} | {o[1]*1000:.2f} | {o[2]*57.29578:.3f} | {o[3]*100:.1f} % | 1 | 1 |")
        for label, g in peers.items():
            if group not in g:
                continue
            p = stats(g[group])
            print(f"| {group} | {label} | {len(g[group])} | {p[0]:.3f} | {p[1]*1000:.2f} | {p[2]*57.29578:.3f} | {p[3]*100:.1f} % | "
                  f"{o[0]/p[0]:.3f} | {o[1]/max(p[1],1e-12):.2f} |")

if __name__ == "__main__":
    main(sys.argv[1], [(a.split("=", 1)[0], a.split("=", 1)[1]) for a in sys.argv[2:]])
