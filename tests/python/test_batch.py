"""cubist.batch on a LocalCluster and on a scheduler and workers started apart, all on 127.0.0.1:
bit for bit the command's results, records, resume, a corrupt file, a killed worker, a lost
scheduler, and Dask missing."""

import json
import os
import signal
import socket
import subprocess
import sys
import time

import pytest

import cubist

distributed = pytest.importorskip("distributed")
from cubist import batch  # noqa: E402

CUBIST_EXE = os.environ.get("CUBIST_EXE", "cubist")


def cli(*args):
    subprocess.run([CUBIST_EXE, *map(str, args)], check=True, capture_output=True)


def run_batch(*args, check=None):
    process = subprocess.run([sys.executable, "-m", "cubist.batch", *map(str, args)], capture_output=True, text=True)
    if check is not None:
        assert process.returncode == check, process.stdout + process.stderr
    return process


def records_of(out):
    return [json.loads(line) for line in (out / "cubist-batch.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Three meshes in two formats and a subfolder, a corrupt file, two variants."""
    root = tmp_path_factory.mktemp("inputs")
    (root / "parts").mkdir()
    cli("generate", "sphere", "--detail", 3, "-o", root / "sphere.obj")
    cli("generate", "torus", "--detail", 3, "-o", root / "parts" / "torus.ply")
    cli("generate", "blob", "--detail", 3, "-o", root / "parts" / "blob.stl")
    (root / "parts" / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
    variants = root.parent / "variants.csv"
    variants.write_text("name,lambda,style\nsoft,0.2,\nocta,0.5,octahedron\n")
    return root, variants


def test_outputs_equal_the_command_records_match_and_a_corrupt_file_is_recorded(inputs, tmp_path):
    root, variants = inputs
    out = tmp_path / "out"
    process = run_batch(root, "-o", out, "--variants", variants, "--workers", 2, check=1)
    assert "6 done, 2 failed" in process.stdout
    records = records_of(out)
    assert len(records) == 8
    failed = [r for r in records if r["error"]]
    assert len(failed) == 2 and all("broken.obj:3" in r["error"] for r in failed)
    for r in records:
        if r["error"]:
            assert not os.path.exists(r["output"])
            continue
        options = ["--lambda", "0.2"] if r["variant"] == "soft" else ["--lambda", "0.5", "--style", "octahedron"]
        reference = tmp_path / ("reference" + os.path.splitext(r["output"])[1])
        cli("stylize", r["input"], "-o", reference, *options, "--quiet")
        assert open(r["output"], "rb").read() == reference.read_bytes(), r["output"]
        assert r["vertices"] == len(cubist.read_mesh(r["input"]).V)
        assert r["stop_reason"] == "reldV"
        if r["variant"] == "soft":  # the cube measure, for the cube style only
            assert r["cubeness_after"] < r["cubeness_before"]
        else:
            assert r["cubeness_after"] is None
        assert r["seconds"] > 0 and r["peak_memory_mb"] > 0
    names = sorted(os.path.relpath(r["output"], out) for r in records if not r["error"])
    assert names == sorted(
        ["sphere.soft.obj", "sphere.octa.obj", "parts/torus.soft.ply", "parts/torus.octa.ply",
         "parts/blob.soft.stl", "parts/blob.octa.stl"]
    )


def test_resume_skips_done_work_and_redoes_a_changed_option(inputs, tmp_path):
    root, _ = inputs
    out = tmp_path / "out"
    files = [root / "sphere.obj", root / "parts" / "torus.ply"]
    run_batch(*files, "-o", out, "--workers", 1, check=0)
    made = {p: p.stat().st_mtime_ns for p in out.glob("*.*") if p.suffix != ".jsonl"}
    assert len(made) == 2
    again = run_batch(*files, "-o", out, "--workers", 1, check=0)
    assert "2 tasks, 2 done before, 0 to run" in again.stderr
    assert {p: p.stat().st_mtime_ns for p in made} == made
    changed = run_batch(*files, "-o", out, "--workers", 1, "--lambda", 0.4, check=0)
    assert "2 done before" not in changed.stderr and len(records_of(out)) == 4
    forced = batch.run([files[0]], out, {"lambda": 0.4}, workers=1, force=True)
    assert len(forced) == 1 and forced[0]["error"] is None


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def cluster(tmp_path):
    """A dask-scheduler and a dask-worker with two worker processes, started apart, on 127.0.0.1."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = subprocess.Popen(
        ["dask-scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    workers = subprocess.Popen(
        ["dask-worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    client = distributed.Client(address, timeout="20s")
    client.wait_for_workers(2, timeout=60)
    yield address, client, scheduler
    client.close()
    for process in (workers, scheduler):
        if process.poll() is None:
            process.terminate()
            process.wait(timeout=30)


def big_meshes(tmp_path, count):
    folder = tmp_path / "big"
    folder.mkdir()
    for k in range(count):
        cli("generate", "sphere", "--detail", 6, "-o", folder / f"sphere{k}.obj")
    return folder


def start_batch_on(address, folder, out):
    """The batch command on the cluster at `address`, running while the test does its harm."""
    return subprocess.Popen(
        [sys.executable, "-m", "cubist.batch", folder, "-o", out, "--scheduler", address, "--threads-per-task", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )


def test_a_worker_killed_mid_task_has_its_task_run_again(tmp_path, cluster):
    address, client, _ = cluster
    folder, out = big_meshes(tmp_path, 3), tmp_path / "out"
    process = start_batch_on(address, folder, out)
    victim = None
    deadline = time.time() + 120
    while victim is None and time.time() < deadline:
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            time.sleep(0.5)  # well inside its solve
            victim = client.run(os.getpid, workers=[busy[0]])[busy[0]]
        time.sleep(0.05)
    assert victim is not None, "no task ever ran"
    os.kill(victim, signal.SIGKILL)
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stdout + stderr
    records = records_of(out)
    assert len(records) == 3 and all(r["error"] is None for r in records)
    leftovers = [p.name for p in out.rglob("*") if p.name.startswith(".")]
    assert leftovers == []
    reference = tmp_path / "reference.obj"
    cli("stylize", folder / "sphere0.obj", "-o", reference, "--quiet")
    assert (out / "sphere0.obj").read_bytes() == reference.read_bytes()


def test_a_lost_scheduler_ends_the_run_clearly_and_the_same_command_resumes(tmp_path, cluster):
    address, client, scheduler = cluster
    folder, out = big_meshes(tmp_path, 4), tmp_path / "out"
    process = start_batch_on(address, folder, out)
    deadline = time.time() + 120
    records = out / "cubist-batch.jsonl"
    while time.time() < deadline and not (records.exists() and records.read_text().strip()):
        time.sleep(0.05)  # until the first task is done and recorded
    scheduler.kill()
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 2, stdout + stderr
    assert "lost the Dask scheduler" in stderr and "run the same command again" in stderr
    done = [r for r in records_of(out) if r["error"] is None]
    assert len(done) >= 1
    resumed = run_batch(folder, "-o", out, "--workers", 2, "--threads-per-task", 1, check=0)
    assert f"{len(done)} done before" in resumed.stderr
    assert len({r["output"] for r in records_of(out) if r["error"] is None}) == 4


def test_bad_batches_are_refused_with_the_reason(inputs, tmp_path):
    root, _ = inputs
    for args, reason in [
        ([tmp_path / "nothing", "-o", tmp_path / "o"], "no such file or folder"),
        ([root, "-o", tmp_path / "o", "--format", "fbx"], "--format fbx"),
        ([root, "-o", tmp_path / "o", "--variants", tmp_path / "v.csv"], "unknown option 'lamda'"),
    ]:
        (tmp_path / "v.csv").write_text("name,lamda\na,0.3\n")
        process = run_batch(*args, check=2)
        assert reason in process.stderr and "Traceback" not in process.stderr


def test_the_module_imports_without_dask_and_batch_says_what_to_install(tmp_path):
    script = (
        "import sys; sys.modules['distributed'] = None\n"
        "import cubist\n"
        "from cubist import batch\n"
        f"sys.exit(batch.main([{str(tmp_path)!r}, '-o', {str(tmp_path / 'o')!r}]))\n"
    )
    cli("generate", "sphere", "--detail", 2, "-o", tmp_path / "s.obj")
    process = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert process.returncode == 2
    assert "python3-distributed" in process.stderr and "Traceback" not in process.stderr
