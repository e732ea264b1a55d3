#!/usr/bin/python3
"""Convergence plots from `cubist stylize --stats` files, as PNG.

Uses Debian's python3-matplotlib (tools/setup.sh installs it); run it with /usr/bin/python3,
which is what the first line names, since a python3 earlier on PATH may lack matplotlib.

  plot_convergence.py history RUN.json [RUN.json ...] -o OUT.png [--labels A,B,...] [--mark-rules]
      energy (minus the lowest energy reached), reldV and mean ADMM iterations per outer iteration
  plot_convergence.py sweep SWEEP.json -o OUT.png
      final energy, cubeness and iterations against lambda, one line per mesh; SWEEP.json is a
      list of {"mesh", "lambda", "energy", "cubeness", "iterations"} records
"""
import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        return json.load(f)


def plot_history(args):
    runs = [load(p) for p in args.runs]
    labels = args.labels.split(",") if args.labels else [r["input"].split("/")[-1] for r in runs]
    if len(labels) != len(runs):
        sys.exit("plot_convergence: --labels needs one label per run")
    lowest = min(min(h["energy"] for h in r["history"]) for r in runs)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for run, label in zip(runs, labels):
        h = run["history"]
        it = [r["iteration"] for r in h]
        axes[0].semilogy(it, [max(r["energy"] - lowest, 1e-12) for r in h], label=label)
        axes[1].semilogy(it, [max(r["reldV"], 1e-12) for r in h], label=label)
        axes[2].plot(it, [r["admm_mean"] for r in h], label=label)
    if args.mark_rules:
        mark_rules(axes, runs[0]["history"])
    axes[0].set_title("energy above the lowest reached")
    axes[0].set_ylabel("E - E_min")
    axes[1].set_title("reldV = max|U - U_prev| / max|U - V|")
    axes[1].set_ylabel("reldV")
    axes[1].axhline(1e-3, color="grey", linestyle=":", linewidth=1)
    axes[2].set_title("ADMM iterations per vertex (mean)")
    axes[2].set_ylabel("iterations")
    for ax in axes:
        ax.set_xlabel("outer iteration")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)


def mark_rules(axes, history):
    """Vertical lines where each stopping rule would have stopped this run."""
    rules = [("reldV < 1e-3", lambda r: r["reldV"] < 1e-3),
             ("reldV < 1e-4", lambda r: r["reldV"] < 1e-4),
             ("dE/E < 1e-5", lambda r: r["energy_change"] is not None and r["energy_change"] < 1e-5),
             ("dE/E < 1e-6", lambda r: r["energy_change"] is not None and r["energy_change"] < 1e-6)]
    colors = ["tab:red", "tab:purple", "tab:green", "tab:olive"]
    for (name, rule), color in zip(rules, colors):
        hit = next((r["iteration"] for r in history if rule(r)), None)
        if hit is None:
            continue
        for ax in axes:
            ax.axvline(hit, color=color, linestyle="--", linewidth=1, label=f"{name}: {hit}")


def plot_sweep(args):
    records = load(args.sweep)
    meshes = sorted({r["mesh"] for r in records}, key=lambda m: [r["mesh"] for r in records].index(m))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for mesh in meshes:
        rows = sorted((r for r in records if r["mesh"] == mesh), key=lambda r: r["lambda"])
        lam = [r["lambda"] for r in rows]
        axes[0].plot(lam, [r["energy"] for r in rows], marker="o", label=mesh)
        axes[1].plot(lam, [r["cubeness"] for r in rows], marker="o", label=mesh)
        axes[2].plot(lam, [r["iterations"] for r in rows], marker="o", label=mesh)
    for ax, title, ylabel in zip(axes, ["final energy", "cubeness (area-weighted mean |n_f|_1)",
                                         "iterations to reldV < 1e-3"],
                                 ["energy", "cubeness", "iterations"]):
        ax.set_title(title)
        ax.set_xlabel("lambda")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    h = sub.add_parser("history", help="energy, reldV and ADMM iterations against iteration")
    h.add_argument("runs", nargs="+", help="--stats JSON files")
    h.add_argument("-o", "--output", required=True, help="PNG to write")
    h.add_argument("--labels", help="comma-separated legend labels, one per run")
    h.add_argument("--mark-rules", action="store_true", help="mark where each stopping rule stops the first run")
    s = sub.add_parser("sweep", help="final energy, cubeness and iterations against lambda")
    s.add_argument("sweep", help="JSON list of sweep records")
    s.add_argument("-o", "--output", required=True, help="PNG to write")
    args = parser.parse_args()
    try:
        plot_history(args) if args.command == "history" else plot_sweep(args)
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"plot_convergence: {e}")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
