"""Many meshes at once, on this machine or a Dask cluster: resumable, every failure recorded.

    python3 -m cubist.batch IN... -o OUT_DIR [stylize's options] [--variants FILE]
        [--scheduler ADDRESS | --workers N] [--threads-per-task T] [--format EXT] [--force] [-q]

or from Python, cubist.batch.run(inputs, out_dir, ...) -> list of records. Each task runs what
`cubist stylize` runs on its file (read, weld, refine, stylize, write atomically) and gives a
record; records are appended to OUT_DIR/cubist-batch.jsonl as tasks finish. Running the same
command again skips every (input, variant) whose output exists and whose record says it was
made from the same file content with the same options.

Dask (dask.distributed) is needed for this module only: Debian's python3-distributed, or
`pip install "dask[distributed]"`.
"""

import argparse
import csv
import hashlib
import json
import os
import sys
import time
from concurrent.futures import CancelledError
from pathlib import Path

EXTENSIONS = (".obj", ".off", ".ply", ".stl", ".gltf", ".glb")
RECORDS = "cubist-batch.jsonl"
# What one task costs in memory, estimated from its file before it is read: about 2.5 kB per
# vertex solved (rockerArm x3, 643k vertices: 1.2 GiB) and 25-100 bytes of file per vertex.
BYTES_PER_FILE_BYTE = 40
BYTES_BASE = 100 << 20


class BatchError(Exception):
    """A problem with the batch itself (not one of its files): said, and the run ends."""


def _distributed():
    try:
        import distributed
    except ImportError:
        raise BatchError(
            "cubist.batch needs Dask's distributed scheduler: apt install python3-distributed (Debian 12), "
            'or pip install "dask[distributed]"'
        ) from None
    return distributed


# -- what to do ------------------------------------------------------------------------------


def collect_inputs(inputs):
    """(path, relative) for every mesh file named or found (recursively) in a named folder;
    `relative` is where its output goes under OUT_DIR."""
    found = []
    for given in inputs:
        path = Path(given)
        if path.is_dir():
            for file in sorted(path.rglob("*")):
                if file.is_file() and file.suffix.lower() in EXTENSIONS:
                    found.append((file, file.relative_to(path)))
        elif path.is_file():
            found.append((path, Path(path.name)))
        else:
            raise BatchError(f"{given}: no such file or folder")
    if not found:
        raise BatchError("no mesh files (" + ", ".join(EXTENSIONS) + ") among the inputs")
    return found


# Option names, as the command line, variant files and run(options=...) spell them, with what
# `cubist stylize` calls them: one table.
OPTIONS = {
    "lambda": ("--lambda", float),
    "style": ("--style", str),
    "orientation": ("--orientation", str),  # "RX RY RZ" in degrees
    "axis_weights": ("--axis-weights", str),  # "X,Y,Z"
    "anchor": ("--anchor", str),
    "up": ("--up", str),
    "weights": ("--weights", str),
    "coarse_levels": ("--coarse-levels", str),
    "refine": ("--refine", str),
    "max_iters": ("--max-iters", int),
    "tolerance": ("--tolerance", float),
    "weld_tolerance": ("--weld-tolerance", float),
    "no_weld": ("--no-weld", bool),
    "plain": ("--plain", bool),
}


def _boolean(value):
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("1", "true", "yes", "on"):
        return True
    if text in ("", "0", "false", "no", "off"):
        return False
    raise ValueError(f"not a yes/no value: '{value}'")


def checked_options(options, where):
    """The options with their types, unknown names and bad values refused naming `where`."""
    out = {}
    for name, value in options.items():
        if name not in OPTIONS:
            raise BatchError(f"{where}: unknown option '{name}' (known: {', '.join(OPTIONS)})")
        if value is None or value == "":
            continue
        kind = OPTIONS[name][1]
        try:
            out[name] = _boolean(value) if kind is bool else kind(value)
        except ValueError as error:
            raise BatchError(f"{where}: {name}: {error}") from None
    return out


def read_variants(path):
    """[(name, options)] from a CSV file (a header row naming 'name' and option columns) or JSON
    lines ({"name": ..., option: value, ...} per line)."""
    text = Path(path).read_text(encoding="utf-8")
    variants = []
    if path.endswith((".jsonl", ".json")):
        for number, line in enumerate(text.splitlines(), 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError as error:
                raise BatchError(f"{path}:{number}: {error.msg}") from None
            if not isinstance(row, dict):
                raise BatchError(f"{path}:{number}: expected an object")
            variants.append((row.pop("name", None), row, f"{path}:{number}"))
    else:
        rows = list(csv.DictReader(text.splitlines()))
        for number, row in enumerate(rows, 2):
            variants.append((row.pop("name", None), row, f"{path}:{number}"))
    out, names = [], set()
    for name, row, where in variants:
        if not name or not str(name).replace("-", "").replace("_", "").isalnum():
            raise BatchError(f"{where}: each variant needs a name of letters, digits, - and _")
        if name in names:
            raise BatchError(f"{where}: variant '{name}' given twice")
        names.add(name)
        out.append((str(name), checked_options(row, where)))
    if not out:
        raise BatchError(f"{path}: no variants")
    return out


def _style(text):
    """A named style, or a style file's polyhedron."""
    if text in ("cube", "octahedron", "dodecahedron"):
        return text
    from .style_file import read_style

    return read_style(text)


def keywords_of(options, input_path, threads):
    """(lam, keywords) of cubist.stylize for one task: what `cubist stylize` does with the same
    options on that file (up defaults to z for STL, as the command's does)."""
    import cubist

    kw = {}
    lam = options.get("lambda", 0.2)
    if "style" in options:
        kw["style"] = _style(options["style"])
    if "orientation" in options:
        angles = [float(a) for a in options["orientation"].replace(",", " ").split()]
        if len(angles) != 3:
            raise BatchError(f"orientation: three angles 'RX RY RZ', got '{options['orientation']}'")
        kw["axes"] = cubist.euler_axes(*angles)
    if "axis_weights" in options:
        kw["axis_weights"] = [float(w) for w in options["axis_weights"].split(",")]
    for name in ("anchor", "weights", "tolerance"):
        if name in options:
            kw[name] = options[name]
    kw["up"] = options.get("up", "z" if Path(input_path).suffix.lower() == ".stl" else "y")
    if "coarse_levels" in options:
        h = options["coarse_levels"]
        kw["coarse_levels"] = None if h == "auto" else 0 if h == "off" else int(h)
    if "refine" in options:
        r = options["refine"]
        kw["refine"] = r if r in ("auto", "off") else int(r)
    if "max_iters" in options:
        kw["max_iterations"] = options["max_iters"]
    if "weld_tolerance" in options:
        kw["weld_tolerance"] = options["weld_tolerance"]
    if options.get("no_weld"):
        kw["weld"] = False
    if options.get("plain"):
        kw["plain"] = True
    if threads:
        kw["threads"] = threads
    return lam, kw


def file_hash(path):
    digest = hashlib.sha256()
    with open(path, "rb") as file:
        for block in iter(lambda: file.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def options_hash(options, extension):
    return hashlib.sha256(json.dumps([options, extension], sort_keys=True).encode()).hexdigest()[:16]


def plan(inputs, out_dir, options, variants, extension):
    """One task (a dict) per (input, variant)."""
    tasks = []
    for path, relative in collect_inputs(inputs):
        content = file_hash(path)
        ext = extension or path.suffix.lower()
        for name, variant in variants:
            merged = {**options, **variant}
            stem = relative.with_suffix("")
            output = stem.parent / (stem.name + (f".{name}" if name else "") + ext)
            tasks.append(
                {
                    "input": str(path.resolve()),
                    "variant": name,
                    "output": str(Path(out_dir).resolve() / output),
                    "options": merged,
                    "input_hash": content,
                    "options_hash": options_hash(merged, ext),
                    "memory": BYTES_BASE + BYTES_PER_FILE_BYTE * path.stat().st_size,
                }
            )
    return tasks


# -- one task, on a worker -------------------------------------------------------------------


def _peak_memory_reset():
    try:  # Linux: writing 5 resets the process's peak resident size (VmHWM)
        with open("/proc/self/clear_refs", "w") as refs:
            refs.write("5")
    except OSError:
        pass


def _peak_memory_mb():
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def _cubeness(V, F, axes):
    """The area-weighted mean |A^T n|_1 over faces (the cube measure of `cubist stylize`'s summary)."""
    import numpy as np

    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    area = np.linalg.norm(n, axis=1)
    keep = area > 0
    if not keep.any():
        return None
    unit = n[keep] / area[keep, None]
    return float(np.average(np.abs(unit @ axes).sum(axis=1), weights=area[keep]))


def run_task(task, threads=0, seconds=0.0):
    """Stylizes one (input, variant) and writes its output (atomically); returns its record. A
    file cubist refuses, or a solve over `seconds`, is a record with an error, never an exception."""
    import numpy as np

    import cubist

    _peak_memory_reset()
    start = time.perf_counter()
    record = {key: task[key] for key in ("input", "variant", "output", "input_hash", "options_hash")}
    record.update(vertices=None, iterations=None, stop_reason=None, energy=None, cubeness_before=None,
                  cubeness_after=None, warnings=[], error=None)
    try:
        lam, kw = keywords_of(task["options"], task["input"], threads)
        if seconds > 0:
            kw["time_budget"] = seconds
        mesh = cubist.read_mesh(task["input"])
        U, stats = cubist.stylize(mesh.V, mesh.F, lam, **kw)
        record.update(vertices=len(mesh.V), iterations=stats["iterations"], stop_reason=stats["stop_reason"],
                      energy=stats["energy"], warnings=stats["warnings"])
        if kw.get("style", "cube") == "cube":  # the cube measure says nothing of another style's fit
            axes = np.asarray(kw.get("axes", np.eye(3)))
            record.update(cubeness_before=_cubeness(mesh.V, mesh.F, axes), cubeness_after=_cubeness(U, mesh.F, axes))
        if stats["stop_reason"] == "time_budget":
            record["error"] = f"over the task's time budget of {seconds:g} s after {stats['iterations']} iterations; not written"
        else:
            Path(task["output"]).parent.mkdir(parents=True, exist_ok=True)
            cubist.write_mesh(task["output"], mesh, U)
    except (cubist.InputError, BatchError, OSError, ValueError) as error:
        record["error"] = str(error).splitlines()[0] if str(error) else type(error).__name__
    except MemoryError:
        record["error"] = "out of memory"
    record["seconds"] = time.perf_counter() - start
    record["peak_memory_mb"] = _peak_memory_mb()
    return record


# -- the batch -------------------------------------------------------------------------------


def load_records(out_dir):
    """The last record of each (input, variant) in OUT_DIR's records file; lines cut short by a
    crash are skipped."""
    latest = {}
    path = Path(out_dir) / RECORDS
    if path.exists():
        for line in path.read_text(encoding="utf-8").splitlines():
            try:
                record = json.loads(line)
                latest[(record["input"], record["variant"])] = record
            except (json.JSONDecodeError, KeyError, TypeError):
                continue
    return latest


def is_done(task, record):
    return (
        record is not None
        and record.get("error") is None
        and record.get("input_hash") == task["input_hash"]
        and record.get("options_hash") == task["options_hash"]
        and Path(task["output"]).exists()
    )


def _cluster(workers, threads_per_task):
    """A LocalCluster of worker processes, one task at a time each, sized from the cores and memory."""
    distributed = _distributed()
    cores = os.cpu_count() or 1
    if workers is None:
        workers = max(1, cores // (threads_per_task or 1))
    memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    per_worker = int(0.9 * memory / workers)
    cluster = distributed.LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, memory_limit=per_worker,
        resources={"memory": per_worker}, dashboard_address=None, host="127.0.0.1",
    )
    threads = threads_per_task or max(1, cores // workers)
    return cluster, threads, per_worker


def summary_table(records, seconds):
    ok = [r for r in records if r["error"] is None]
    failed = [r for r in records if r["error"] is not None]
    vertices = sum(r["vertices"] or 0 for r in ok)
    lines = [f"{len(ok)} done, {len(failed)} failed in {seconds:.1f} s ({vertices / max(seconds, 1e-9):,.0f} vertices/s)"]
    width = max([len(Path(r["output"]).name) for r in records] + [6])
    lines.append(f"{'output':<{width}}  {'vertices':>9}  {'iters':>5}  {'cubeness':>15}  {'seconds':>7}  {'MiB':>6}")
    for r in records:
        if r["error"] is None:
            cube = f"{r['cubeness_before']:.3f} -> {r['cubeness_after']:.3f}" if r["cubeness_before"] else ""
            memory = f"{r['peak_memory_mb']:.0f}" if r["peak_memory_mb"] else ""
            lines.append(
                f"{Path(r['output']).name:<{width}}  {r['vertices']:>9}  {r['iterations']:>5}  {cube:>15}  "
                f"{r['seconds']:>7.2f}  {memory:>6}"
            )
        else:
            lines.append(f"{Path(r['output']).name:<{width}}  FAILED: {r['error']}")
    return "\n".join(lines)


def run(inputs, out_dir, options=None, variants=None, scheduler=None, workers=None, threads_per_task=None,
        format=None, force=False, task_seconds=0.0, quiet=True, progress=None):
    """Stylizes every mesh of `inputs` (files or folders) with `options` (a dict of OPTIONS names),
    once per variant ([(name, options)]), into `out_dir`; returns the records of the tasks run now
    (skipped ones are not run again unless `force`). `scheduler`: the address of a running Dask
    scheduler; else a LocalCluster of `workers` processes."""
    if scheduler is not None and workers is not None:
        raise BatchError("give --scheduler or --workers, not both")
    extension = None
    if format:
        extension = "." + format.lower().lstrip(".")
        if extension not in EXTENSIONS:
            raise BatchError(f"--format {format}: one of " + ", ".join(e[1:] for e in EXTENSIONS))
    options = checked_options(options or {}, "options")
    variants = variants or [(None, {})]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tasks = plan(inputs, out, options, variants, extension)
    if len({t["output"] for t in tasks}) != len(tasks):
        raise BatchError("two inputs would write the same output (same name in two named files?)")
    previous = load_records(out)
    todo = [t for t in tasks if force or not is_done(t, previous.get((t["input"], t["variant"])))]
    if not quiet:
        print(f"cubist.batch: {len(tasks)} tasks, {len(tasks) - len(todo)} done before, {len(todo)} to run", file=sys.stderr)
    if not todo:
        return []
    distributed = _distributed()
    cluster = None
    if scheduler is None:
        cluster, threads, per_worker = _cluster(workers, threads_per_task)
        client = distributed.Client(cluster)
    else:
        threads, per_worker = threads_per_task or 0, None
        try:
            client = distributed.Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as error:
            raise BatchError(f"cannot reach the Dask scheduler at {scheduler}: {error}") from None
    records = []
    try:
        futures = {}
        for task in todo:
            extra = {"resources": {"memory": min(task["memory"], per_worker)}} if per_worker else {}
            future = client.submit(run_task, task, threads, task_seconds, pure=False, **extra)
            futures[future] = task
        with (out / RECORDS).open("a", encoding="utf-8") as log:
            for future in distributed.as_completed(futures):
                task = futures[future]
                try:
                    record = future.result()
                except distributed.KilledWorker:
                    record = _failed(task, "its worker died each time it ran it (out of memory, or a crash)")
                except (OSError, TimeoutError, CancelledError):
                    raise  # the scheduler is gone: below
                except Exception as error:  # the task's own failures are records already: this is Dask's
                    record = _failed(task, f"{type(error).__name__}: {error}")
                log.write(json.dumps(record) + "\n")
                log.flush()
                os.fsync(log.fileno())
                records.append(record)
                if progress is not None:
                    progress(record, len(todo))
    except (OSError, TimeoutError, CancelledError) as error:
        raise BatchError(
            f"lost the Dask scheduler after {len(records)} of {len(todo)} tasks ({type(error).__name__}); the records "
            f"so far are in {out / RECORDS}: run the same command again to go on"
        ) from None
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return records  # in the order they finished


def _failed(task, error):
    record = {key: task[key] for key in ("input", "variant", "output", "input_hash", "options_hash")}
    record.update(vertices=None, iterations=None, stop_reason=None, energy=None, cubeness_before=None,
                  cubeness_after=None, warnings=[], error=error, seconds=None, peak_memory_mb=None)
    return record


# -- the command line ------------------------------------------------------------------------


def parser():
    p = argparse.ArgumentParser(
        prog="python3 -m cubist.batch",
        description="Stylize many meshes at once on this machine (a Dask LocalCluster) or a Dask cluster.",
    )
    p.add_argument("inputs", nargs="+", help="mesh files, or folders searched recursively")
    p.add_argument("-o", "--output", required=True, help="output folder: the inputs' tree mirrored under it")
    for name, (flag, kind) in OPTIONS.items():
        if kind is bool:
            p.add_argument(flag, dest=name, action="store_true", default=None, help=f"as cubist stylize {flag}")
        elif name == "orientation":
            p.add_argument(flag, dest=name, nargs=3, metavar=("RX", "RY", "RZ"), help=f"as cubist stylize {flag}")
        else:
            p.add_argument(flag, dest=name, type=kind, help=f"as cubist stylize {flag}")
    p.add_argument("--variants", help="CSV (a header row: name and option columns) or JSON lines of option sets")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://HOST:PORT)")
    where.add_argument("--workers", type=int, help="worker processes of the LocalCluster (default: one per core)")
    p.add_argument("--threads-per-task", type=int, help="threads each solve uses (default: cores / workers)")
    p.add_argument("--format", help="output format (obj, off, ply, stl, gltf, glb); default the input's")
    p.add_argument("--task-seconds", type=float, default=0.0, help="end a solve past this many seconds (0: off)")
    p.add_argument("--force", action="store_true", help="redo tasks already done")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    options = {name: getattr(args, name) for name in OPTIONS if getattr(args, name) is not None}
    if "orientation" in options:
        options["orientation"] = " ".join(options["orientation"])
    bar = None
    try:
        variants = read_variants(args.variants) if args.variants else None
        progress = None
        if not args.quiet and sys.stderr.isatty():
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                bar = tqdm(unit="mesh", dynamic_ncols=True)
                counts = {"vertices": 0, "failed": 0, "start": time.perf_counter()}

                def progress(record, total):
                    bar.total = total
                    counts["vertices"] += record["vertices"] or 0
                    counts["failed"] += record["error"] is not None
                    rate = counts["vertices"] / max(time.perf_counter() - counts["start"], 1e-9)
                    bar.set_postfix_str(f"{rate:,.0f} vertices/s, {counts['failed']} failed")
                    bar.update(1)

        start = time.perf_counter()
        records = run(
            args.inputs, args.output, options, variants, scheduler=args.scheduler, workers=args.workers,
            threads_per_task=args.threads_per_task, format=args.format, force=args.force,
            task_seconds=args.task_seconds, quiet=args.quiet, progress=progress,
        )
    except BatchError as error:
        print(f"cubist.batch: error: {error}", file=sys.stderr)
        return 2
    finally:
        if bar is not None:
            bar.close()
    if not args.quiet and records:
        print(summary_table(records, time.perf_counter() - start))
    return 1 if any(r["error"] is not None for r in records) else 0


if __name__ == "__main__":
    sys.exit(main())
