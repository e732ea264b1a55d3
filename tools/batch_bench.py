"""cubist.batch against a shell loop of `cubist stylize` on the same files (printed, not asserted).

    PYTHONPATH=build/python /usr/bin/python3 tools/batch_bench.py build/cubist WORK [COUNT] [SHARED_MESHES]

COUNT generated meshes (blobs, spheres, tori, bumpy meshes of 2.5k-41k vertices) plus the shared
meshes, if given: the loop runs one `cubist stylize` after another (each on every core), the batch
a LocalCluster of one worker process per core, one thread each. Prints meshes and vertices per
second of both, their ratio, whether every output is the same bit for bit, and the scheduler's
own cost per task (no-op tasks through the same cluster).
"""

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import distributed

from cubist import batch



def main():
    # Guarded: the LocalCluster's worker processes import this file again (spawn).
    exe, work = sys.argv[1], Path(sys.argv[2])
    count = int(sys.argv[3]) if len(sys.argv) > 3 else 200
    shared = Path(sys.argv[4]) if len(sys.argv) > 4 else None

    inputs = work / "inputs"
    if inputs.exists():
        shutil.rmtree(inputs)
    inputs.mkdir(parents=True)
    kinds = [("blob", ["--detail", "4"]), ("sphere", ["--detail", "5"]), ("torus", ["--detail", "4"]),
             ("bumpy", ["--vertices", "20000"]), ("sphere", ["--detail", "6"]), ("bumpy", ["--vertices", "5000"])]
    for k in range(count):
        shape, size = kinds[k % len(kinds)]
        subprocess.run([exe, "generate", shape, *size, "-o", str(inputs / f"{k:03d}_{shape}.obj"), "-q"], check=True)
    if shared is not None:
        for mesh in sorted(shared.glob("*.obj")):
            shutil.copy(mesh, inputs / mesh.name)
    files = sorted(inputs.iterdir())

    loop_out = work / "loop"
    shutil.rmtree(loop_out, ignore_errors=True)
    loop_out.mkdir()
    start = time.perf_counter()
    for f in files:
        subprocess.run([exe, "stylize", str(f), "-o", str(loop_out / f.name), "-q"], check=True)
    loop_seconds = time.perf_counter() - start

    batch_out = work / "batch"
    shutil.rmtree(batch_out, ignore_errors=True)
    start = time.perf_counter()
    records = batch.run([inputs], batch_out, workers=os.cpu_count(), threads_per_task=1)
    batch_seconds = time.perf_counter() - start

    vertices = sum(r["vertices"] for r in records)
    same = all((batch_out / f.name).read_bytes() == (loop_out / f.name).read_bytes() for f in files)
    failed = sum(r["error"] is not None for r in records)
    print(f"{len(files)} meshes, {vertices:,} vertices, {os.cpu_count()} cores")
    print(f"shell loop: {loop_seconds:7.1f} s  {len(files) / loop_seconds:6.2f} meshes/s  {vertices / loop_seconds:9,.0f} vertices/s")
    print(f"batch:      {batch_seconds:7.1f} s  {len(files) / batch_seconds:6.2f} meshes/s  {vertices / batch_seconds:9,.0f} vertices/s"
          f"  (cluster start included)")
    print(f"batch / loop: {loop_seconds / batch_seconds:.2f}x; outputs the same bit for bit: {same}; failed: {failed}")

    cluster = distributed.LocalCluster(n_workers=os.cpu_count(), threads_per_worker=1, dashboard_address=None, host="127.0.0.1")
    client = distributed.Client(cluster)
    client.submit(batch.file_hash, str(files[0])).result()  # warm
    tasks = 500
    start = time.perf_counter()
    futures = [client.submit(os.getpid, pure=False) for _ in range(tasks)]
    distributed.wait(futures)
    overhead = (time.perf_counter() - start) / tasks
    client.close()
    cluster.close()
    print(f"scheduler cost per task: {overhead * 1e3:.1f} ms ({tasks} no-op tasks)")


if __name__ == "__main__":
    main()
