"""How interactive `cubist preview` is on large meshes: scripted drags under Xvfb (printed, not asserted).

    /usr/bin/python3 tools/preview_bench.py build/cubist WORK SHARED_MESHES [--sizes 100k,643k] [--backend cpu]

For each mesh (bunny subdivided twice: 98,722 vertices; rockerArm three times: 642,816), a
`cubist preview --script` run in an 800x600 window: converge, place two handles (one held, one
dragged), drag the second for 60 frames, orbit for 40 frames while the solver is still on it,
wait until converged. From the run's --timing record it prints:
- updates/s: new shapes shown during the drag (positions solved with newer controls than the
  last shown, uploaded to the window);
- latency: from a cursor event to the first frame showing a solve that used it (median, 90%);
- converged: seconds from the release to the solver stopping on the last controls;
- frames/s: the window's frames (each a round of its loop, drawn when the picture changes) from
  the drag to convergence, the longest gap between two, and the frames drawn during the orbit
  (every one changes the view) and how many of those drew the display level.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

WIDTH, HEIGHT = 800, 600


def script_for(prefix, held, dragged):
    cx, cy = WIDTH // 2, HEIGHT // 2
    (hx, hy), (dx, dy) = held, dragged
    return "\n".join([
        "wait",
        f"drag {hx} {hy} {hx} {hy} 1",  # held
        f"drag {dx} {dy} {dx} {dy} 1",  # the one dragged
        "wait",
        f"save-controls {prefix}",
        "# the drag, one move a frame",
        f"drag {dx} {dy} {dx + 60} {dy - 60} 60",
        "# orbit while the solver is still on it",
        f"move {cx - 200} {cy + 200}", "down middle",
        *[f"move {cx - 200 + 10 * k} {cy + 200}" for k in range(1, 41)],
        "up middle",
        "wait",
        "",
    ])


def percentile(values, q):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


DRAG_LINE, ORBIT_FIRST, ORBIT_LAST = 7, 9, 51  # lines of script_for's script


def analyse(timeline):
    events = [json.loads(line) for line in timeline.read_text().splitlines()]
    script = [e for e in events if e["event"] == "script"]
    drag_events = [e for e in script if e["iteration"] == DRAG_LINE]
    start = drag_events[0]["t"]
    orbit = [e for e in script if ORBIT_FIRST <= e["iteration"] <= ORBIT_LAST]
    orbit_start, orbit_end = orbit[0]["t"], orbit[-1]["t"]
    first_drag_controls = drag_events[0]["controls"]
    drag = [e for e in events if e["event"] == "sent" and e["controls"] > first_drag_controls]
    release = drag[-1]["t"]
    shown = [e for e in events if e["event"].startswith("shown")]
    # A new shape: shown with positions of newer controls than the last shown (an upload for the
    # markers alone shows the same positions again).
    updates, last = [], first_drag_controls
    for e in shown:
        if start <= e["t"] <= release + 1e-9 and e["controls"] > last:
            updates.append(e)
            last = e["controls"]
    latencies = []
    for e in drag:
        first = next((s for s in shown if s["t"] >= e["t"] and s["controls"] >= e["controls"]), None)
        if first is not None:
            latencies.append(first["t"] - e["t"])
    converged = next((e for e in events if e["event"] == "converged" and e["controls"] == drag[-1]["controls"]), None)
    end = converged["t"] if converged else events[-1]["t"]
    frames = [e["t"] for e in events if e["event"] == "frame" and start <= e["t"] <= end]
    gaps = [b - a for a, b in zip(frames, frames[1:])]
    orbit_drawn = [e for e in events if e["event"].startswith("drawn") and orbit_start <= e["t"] <= orbit_end]
    return {
        "drag_s": release - start,
        "updates_per_s": len(updates) / max(release - start, 1e-9),
        "latency_median_ms": 1e3 * statistics.median(latencies),
        "latency_p90_ms": 1e3 * percentile(latencies, 0.9),
        "converged_after_release_s": converged["t"] - release if converged else float("nan"),
        "frames_per_s": len(frames) / max(end - start, 1e-9),
        "longest_frame_gap_ms": 1e3 * max(gaps),
        "orbit_frames_per_s": len(orbit_drawn) / max(orbit_end - orbit_start, 1e-9),
        "orbit_coarse_frames": sum(1 for e in orbit_drawn if e["event"] == "drawn coarse"),
        "orbit_frames": len(orbit_drawn),
    }


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("exe")
    parser.add_argument("work", type=Path)
    parser.add_argument("shared", type=Path)
    parser.add_argument("--sizes", default="100k,643k")
    parser.add_argument("--backend", default="cpu")
    args = parser.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    # Pixels on each mesh in the default (iso, y up) view: a handle held on the body, one dragged
    # from a part that sticks out.
    meshes = {"100k": ("bunny", 2, (500, 330), (290, 250)), "643k": ("rockerArm", 3, (250, 300), (540, 200))}
    rows = []
    for size in args.sizes.split(","):
        name, levels, held, dragged = meshes[size]
        mesh = args.work / f"{name}_x{levels}.obj"
        if not mesh.exists():
            subprocess.run([args.exe, "subdivide", str(args.shared / f"{name}.obj"), "-o", str(mesh),
                            "--levels", str(levels), "-q"], check=True)
        prefix = args.work / f"{name}_controls"
        script = args.work / f"{name}_script.txt"
        script.write_text(script_for(prefix, held, dragged))
        timeline = args.work / f"{name}_timing.jsonl"
        run = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1024x768x24", args.exe, "preview", str(mesh),
                              "--size", f"{WIDTH}x{HEIGHT}", "--backend", args.backend, "-q", "--script",
                              str(script), "--timing", str(timeline)], capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"{mesh}: cubist preview failed: {run.stderr}")
        pins = Path(f"{prefix}.pins").read_text().splitlines()
        if len(pins) != 2:
            sys.exit(f"{mesh}: the script placed {len(pins)} handles, not 2 (the pixels missed the mesh)")
        row = {"mesh": f"{name} x{levels}", **analyse(timeline)}
        rows.append(row)
        print(json.dumps(row))
    print()
    print("| mesh | updates/s in the drag | latency median / 90% | converged after release | frames/s, longest gap "
          "| orbit: frames drawn/s (display level) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['mesh']} | {r['updates_per_s']:.1f} | {r['latency_median_ms']:.0f} / {r['latency_p90_ms']:.0f} ms | "
              f"{r['converged_after_release_s']:.2f} s | {r['frames_per_s']:.1f}, {r['longest_frame_gap_ms']:.0f} ms | "
              f"{r['orbit_frames_per_s']:.1f} ({r['orbit_coarse_frames']} of {r['orbit_frames']}) |")


if __name__ == "__main__":
    main()
