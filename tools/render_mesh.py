#!/usr/bin/python3
"""Renders OBJ or OFF meshes side by side into one PNG with matplotlib (flat shading, one light).

  render_mesh.py OUT.png MESH [MESH ...] [--titles A,B,...] [--view AZIMUTH,ELEVATION]

A stand-in until `cubist render` exists: slow on big meshes, but it needs only Debian's
python3-matplotlib (run with /usr/bin/python3, which the first line names).
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402


def load(path):
    V, F = [], []
    with open(path) as f:
        lines = f.read().split("\n")
    if path.lower().endswith(".off"):
        rows = [l.split("#")[0].split() for l in lines]
        rows = [r for r in rows if r]
        counts = rows[0][1:] if len(rows[0]) > 1 else rows[1]
        start = 1 if len(rows[0]) > 1 else 2
        n, m = int(counts[0]), int(counts[1])
        V = [[float(x) for x in r[:3]] for r in rows[start:start + n]]
        for r in rows[start + n:start + n + m]:
            k = int(r[0])
            F += [[int(r[1]), int(r[1 + j]), int(r[2 + j])] for j in range(1, k - 1)]
    else:
        for line in lines:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                V.append([float(x) for x in t[1:4]])
            elif t[0] == "f":
                idx = [int(x.split("/")[0]) for x in t[1:]]
                idx = [i - 1 if i > 0 else len(V) + i for i in idx]
                F += [[idx[0], idx[j], idx[j + 1]] for j in range(1, len(idx) - 1)]
    return np.array(V), np.array(F)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("output")
    parser.add_argument("meshes", nargs="+")
    parser.add_argument("--titles")
    parser.add_argument("--view", default="-60,20", help="azimuth,elevation in degrees")
    args = parser.parse_args()
    titles = args.titles.split(",") if args.titles else [m.split("/")[-1] for m in args.meshes]
    azimuth, elevation = (float(x) for x in args.view.split(","))
    fig = plt.figure(figsize=(3.6 * len(args.meshes), 3.8))
    light = np.array([0.3, -0.5, 0.8])
    light /= np.linalg.norm(light)
    for k, (path, title) in enumerate(zip(args.meshes, titles)):
        try:
            V, F = load(path)
        except (OSError, ValueError, IndexError) as e:
            sys.exit(f"render_mesh: {path}: {e}")
        tri = V[F]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.linalg.norm(n, axis=1)[:, None] + 1e-30
        shade = 0.25 + 0.75 * np.clip(n @ light, 0, 1)
        ax = fig.add_subplot(1, len(args.meshes), k + 1, projection="3d")
        ax.add_collection3d(Poly3DCollection(tri, facecolors=plt.cm.bone(shade), edgecolor="none"))
        centre, radius = (V.max(0) + V.min(0)) / 2, (V.max(0) - V.min(0)).max() / 2
        for axis, c in zip("xyz", centre):
            getattr(ax, f"set_{axis}lim")(c - radius, c + radius)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elevation, azimuth)
        ax.set_axis_off()
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(args.output, dpi=100)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
