#!/usr/bin/python3
"""Runs the convergence study of docs/convergence.md and makes its figures.

  tools/convergence_study.py [--cubist build/cubist] [--shared ../shared] [--out docs/figures]

Every figure and table of docs/convergence.md comes from one run of this script: it calls
`cubist stylize` with --stats for each experiment, keeps the records in OUT/study.json and draws
the PNGs with tools/plot_convergence.py. Uses Debian's /usr/bin/python3 with python3-matplotlib.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def stylize(cubist, mesh, work, name, *options):
    stats = os.path.join(work, name + ".json")
    out = os.path.join(work, name + ".obj")
    # --plain: the study is of DESIGN.md's iteration, the one the authors run.
    subprocess.run([cubist, "stylize", mesh, "-o", out, "--stats", stats, "-q", "--backend", "cpu", "--plain", *options],
                   check=True)
    with open(stats) as f:
        run = json.load(f)
    run["stats_file"] = stats
    run["output_file"] = out
    return run


def summary(run):
    return {"iterations": run["iterations"], "stop_reason": run["stop_reason"],
            "seconds": round(run["seconds"]["iterations"], 3), "energy": run["energy"]["energy"],
            "cubeness": run["cubeness"]["result"],
            "admm_mean": round(sum(h["admm_mean"] for h in run["history"]) / len(run["history"]), 3)}


def plot(*args):
    subprocess.run([sys.executable, os.path.join(HERE, "plot_convergence.py"), *args], check=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cubist", default=os.path.join(HERE, "..", "build", "cubist"))
    parser.add_argument("--shared", default=os.path.join(HERE, "..", "..", "shared"))
    parser.add_argument("--out", default=os.path.join(HERE, "..", "docs", "figures"))
    args = parser.parse_args()
    meshes = os.path.join(args.shared, "meshes")
    if not os.path.isdir(meshes):
        sys.exit(f"convergence_study: no shared meshes at {meshes}")
    os.makedirs(args.out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="cubist-study-")
    mesh = lambda name: os.path.join(meshes, name + ".obj")  # noqa: E731
    study = {}

    # 1. Stopping rules on three meshes, each alone.
    rules = {"reldV<1e-3 (authors)": [], "reldV<1e-4": ["--tol", "1e-4"],
             "dE/E<1e-5": ["--tol", "0", "--energy-tol", "1e-5"],
             "dE/E<1e-6": ["--tol", "0", "--energy-tol", "1e-6"],
             "time 0.2 s": ["--tol", "0", "--time-budget", "0.2"],
             "100 iterations": ["--tol", "0", "--max-iters", "100"]}
    study["stopping"] = {}
    for name in ["spot", "bunny", "rockerArm"]:
        study["stopping"][name] = {rule: summary(stylize(args.cubist, mesh(name), work, f"stop-{name}-{k}", *opts))
                                   for k, (rule, opts) in enumerate(rules.items())}
    long_run = stylize(args.cubist, mesh("bunny"), work, "bunny-long", "--tol", "1e-5", "--max-iters", "2000")
    plot("history", long_run["stats_file"], "-o", os.path.join(args.out, "stopping_bunny.png"),
         "--labels", "bunny at lambda 0.2", "--mark-rules")

    # 2. Lambda from 0 to 2 on three meshes.
    sweep = []
    for name in ["spot", "bunny", "cactus"]:
        for lam in [0.0, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.0]:
            run = stylize(args.cubist, mesh(name), work, f"sweep-{name}-{lam}", "--lambda", str(lam))
            sweep.append({"mesh": name, "lambda": lam, **summary(run)})
    study["sweep"] = sweep
    with open(os.path.join(work, "sweep.json"), "w") as f:
        json.dump(sweep, f)
    plot("sweep", os.path.join(work, "sweep.json"), "-o", os.path.join(args.out, "lambda_sweep.png"))

    # 3. Warm start on and off.
    warm = stylize(args.cubist, mesh("bunny"), work, "warm")
    cold = stylize(args.cubist, mesh("bunny"), work, "cold", "--no-warm-start")
    study["warm_start"] = {"on": summary(warm), "off": summary(cold)}
    plot("history", warm["stats_file"], cold["stats_file"], "-o", os.path.join(args.out, "warm_start.png"),
         "--labels", "warm start,restart every iteration")

    # 4. ADMM parameters.
    study["admm"] = {}
    runs, labels = [], []
    for rho0 in ["1e-4", "1e-3", "1e-2", "1e-1"]:
        run = stylize(args.cubist, mesh("bunny"), work, f"rho-{rho0}", "--rho0", rho0)
        study["admm"][f"rho0={rho0}"] = summary(run)
        runs.append(run["stats_file"])
        labels.append(f"rho0 {rho0}")
    for mu in ["2", "3", "10", "30"]:
        study["admm"][f"mu={mu}"] = summary(stylize(args.cubist, mesh("bunny"), work, f"mu-{mu}", "--mu", mu))
    plot("history", *runs, "-o", os.path.join(args.out, "admm_rho0.png"), "--labels", ",".join(labels))

    # 5. Non-uniform cubeness: lambda 1 on the upper half of spot (z above the vertex median), 0 below.
    with open(mesh("spot")) as f:
        z = [float(line.split()[3]) for line in f if line.startswith("v ")]
    median = sorted(z)[len(z) // 2]
    lambdas = os.path.join(work, "spot_upper.txt")
    with open(lambdas, "w") as f:
        f.writelines("1\n" if v > median else "0\n" for v in z)
    uniform = stylize(args.cubist, mesh("spot"), work, "spot-uniform", "--lambda", "0.5")
    upper = stylize(args.cubist, mesh("spot"), work, "spot-upper", "--lambda-file", lambdas)
    study["nonuniform"] = {"uniform 0.5": summary(uniform), "upper half 1, lower 0": summary(upper),
                           "part_cubeness": part_cubeness(upper["output_file"], z, median)}
    plot("history", uniform["stats_file"], upper["stats_file"], "-o", os.path.join(args.out, "nonuniform.png"),
         "--labels", "lambda 0.5 everywhere,lambda 1 above the median z and 0 below")

    with open(os.path.join(args.out, "study.json"), "w") as f:
        json.dump(study, f, indent=1)
    print(json.dumps(study, indent=1))


def part_cubeness(obj, rest_z, median):
    """Area-weighted mean |n_f|_1 of the faces whose corners are all above, or all below, the median."""
    import math
    V, F = [], []
    with open(obj) as f:
        for line in f:
            t = line.split()
            if t and t[0] == "v":
                V.append([float(x) for x in t[1:4]])
            elif t and t[0] == "f":
                F.append([int(x.split("/")[0]) - 1 for x in t[1:4]])
    sums = {"upper": [0.0, 0.0], "lower": [0.0, 0.0]}
    for a, b, c in F:
        side = "upper" if min(rest_z[a], rest_z[b], rest_z[c]) > median else \
            "lower" if max(rest_z[a], rest_z[b], rest_z[c]) <= median else None
        if side is None:
            continue
        u = [V[b][k] - V[a][k] for k in range(3)]
        w = [V[c][k] - V[a][k] for k in range(3)]
        n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        length = math.sqrt(sum(x * x for x in n))
        if length > 0:
            sums[side][0] += 0.5 * length * sum(abs(x) for x in n) / length
            sums[side][1] += 0.5 * length
    return {side: round(s[0] / s[1], 4) for side, s in sums.items()}


if __name__ == "__main__":
    main()
