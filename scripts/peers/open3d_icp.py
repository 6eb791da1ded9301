#!/usr/bin/python3
"""Runs Open3D point-to-plane ICP on the pairs exported by `icp_bench --export DIR` and prints
one line per pair: name group ms t_err_m r_err_rad. Same clouds, normals, initial guess
(the manifest's, identity when absent) and maximum correspondence distance as ours; 30
iterations at most."""
import sys, time
import numpy as np
import open3d as o3d

def load(path):
    a = np.loadtxt(path, dtype=np.float64, ndmin=2)
    pc = o3d.geometry.PointCloud()
    pc.points = o3d.utility.Vector3dVector(a[:, :3])
    pc.normals = o3d.utility.Vector3dVector(a[:, 3:6])
    return pc

def errors(T, G):
    D = np.linalg.inv(T) @ G
    t = np.linalg.norm(D[:3, 3])
    c = (np.trace(D[:3, :3]) - 1.0) / 2.0
    return t, float(np.arccos(np.clip(c, -1.0, 1.0)))

def main(d, variant):
    for line in open(d + "/manifest.txt"):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        name, group, max_corr = f[0], f[1], float(f[2])
        G = np.eye(4)
        G[:3, :] = np.array([float(x) for x in f[3:15]]).reshape(3, 4)
        guess = np.eye(4)
        if len(f) >= 30:
            guess[:3, :] = np.array([float(x) for x in f[18:30]]).reshape(3, 4)
        src, tgt = load(f"{d}/{name}_src.xyzn"), load(f"{d}/{name}_tgt.xyzn")
        if variant == "tukey":
            est = o3d.pipelines.registration.TransformationEstimationPointToPlane(
                o3d.pipelines.registration.TukeyLoss(k=0.05))
        else:
            est = o3d.pipelines.registration.TransformationEstimationPointToPlane()
        crit = o3d.pipelines.registration.ICPConvergenceCriteria(1e-6, 1e-6, 30)
        reps = 3 if len(src.points) < 50000 else 1
        t0 = time.perf_counter()
        for _ in range(reps):
            r = o3d.pipelines.registration.registration_icp(src, tgt, max_corr, guess, est, crit)
        ms = (time.perf_counter() - t0) * 1000.0 / reps
        te, re = errors(np.asarray(r.transformation), G)
        print(f"{name} {group} {ms:.4f} {te:.6f} {re:.6f}", flush=True)

if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else "plain")
