"""The Python module against the C++ command, bit for bit, and its own promises.

Run by ctest (test `python`) with PYTHONPATH at the built package and CUBIST_EXE at the command.
"""

import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import cubist

CUBIST_EXE = os.environ.get("CUBIST_EXE", "cubist")


def run_cli(*args):
    subprocess.run([CUBIST_EXE, *map(str, args)], check=True, capture_output=True)


@pytest.fixture(scope="module")
def blob(tmp_path_factory):
    path = tmp_path_factory.mktemp("meshes") / "blob.obj"
    run_cli("generate", "blob", "--detail", 3, "-o", path)
    return path


@pytest.mark.parametrize(
    "cli_options, keywords",
    [
        ([], {}),
        (["--lambda", 0.5, "--style", "octahedron"], {"lam": 0.5, "style": "octahedron"}),
        (["--plain", "--lambda", 0.3], {"lam": 0.3, "plain": True}),
        (["--anchor", "bottom", "--weights", "clamped"], {"anchor": "bottom", "weights": "clamped"}),
    ],
)
def test_same_bits_as_the_command(blob, tmp_path, cli_options, keywords):
    out, stats_path = tmp_path / "out.obj", tmp_path / "stats.json"
    run_cli("stylize", blob, "-o", out, "--stats", stats_path, "--threads", 1, *cli_options)
    mesh = cubist.read_mesh(str(blob))
    U, stats = cubist.stylize(mesh.V, mesh.F, threads=1, **keywords)
    assert np.array_equal(U, cubist.read_mesh(str(out)).V)
    command_stats = json.load(open(stats_path))
    assert stats["iterations"] == command_stats["iterations"]
    assert stats["converged"]
    # The iteration records name the same fields (one table, cubist/iteration_fields.h), none
    # missing: ADMM's capped count and residuals, the transfer time, the level.
    record, command_record = stats["history"][0], command_stats["history"][0]
    assert set(record) == set(command_record)
    assert {"admm_capped", "primal_mean", "dual_max", "transfer_ms", "level", "rejected"} <= set(record)
    assert record["energy_change"] is None and command_record["energy_change"] is None
    assert record["iteration"] == command_record["iteration"] == 1 and record["energy"] > 0


@pytest.fixture(scope="module")
def soup_stl(tmp_path_factory):
    """The blob as STL stores it: every triangle with its own three vertices."""
    path = tmp_path_factory.mktemp("meshes") / "blob.stl"
    run_cli("generate", "blob", "--detail", 3, "-o", path)
    return path


@pytest.fixture(scope="module")
def coarse_box(tmp_path_factory):
    path = tmp_path_factory.mktemp("meshes") / "box.obj"
    corners = "0 0 0|2 0 0|2 2 0|0 2 0|0 0 2|2 0 2|2 2 2|0 2 2".split("|")
    faces = "1 4 3 2|5 6 7 8|1 2 6 5|2 3 7 6|3 4 8 7|4 1 5 8".split("|")
    path.write_text("".join(f"v {c}\n" for c in corners) + "".join(f"f {f}\n" for f in faces))
    return path


@pytest.fixture(scope="module")
def coarse_box_stl(coarse_box):
    """The box as a CAD program exports it: a binary STL of 12 triangles, 36 corners."""
    mesh = cubist.read_mesh(coarse_box)
    path = coarse_box.with_suffix(".stl")
    corners = mesh.V[mesh.F].astype(np.float32)
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    records = np.zeros(len(mesh.F), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attribute", "<u2")])
    records["n"] = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    records["v"] = corners
    path.write_bytes(b"coarse box".ljust(80) + np.uint32(len(mesh.F)).tobytes() + records.tobytes())
    return path


@pytest.mark.parametrize("fixture", ["soup_stl", "coarse_box", "coarse_box_stl"])
def test_files_as_read_give_the_command_result(request, tmp_path, fixture):
    """read_mesh + stylize runs the command's pipeline: welded, refined where coarse."""
    source = request.getfixturevalue(fixture)
    out, stats_path = tmp_path / "out.obj", tmp_path / "stats.json"
    run_cli("stylize", source, "-o", out, "--stats", stats_path, "--threads", 1)
    mesh = cubist.read_mesh(source)
    U, stats = cubist.stylize(mesh.V, mesh.F, threads=1)
    command = json.load(open(stats_path))
    assert np.array_equal(U, cubist.read_mesh(out).V)
    assert stats["iterations"] == command["iterations"]
    assert stats["input"]["merged"] == command["weld"]["merged"]
    assert stats["input"]["refinement_levels"] == command["refinement"]["levels"]
    assert stats["energy"] == command["energy"]["energy"]
    assert stats["warnings"] == command["warnings"]


def test_weld_on_by_default_and_off_on_request(soup_stl):
    mesh = cubist.read_mesh(soup_stl)
    W, G, index = cubist.weld(mesh.V, mesh.F)
    assert len(W) < len(mesh.V) and len(G) == len(mesh.F) and index.shape == (len(mesh.V),)
    assert np.array_equal(W[index], mesh.V)  # exact copies: every vertex is its welded one
    assert np.array_equal(index[mesh.F], G)
    U, stats = cubist.stylize(mesh.V, mesh.F, max_iterations=20)
    assert stats["input"]["merged"] == len(mesh.V) - len(W)
    assert np.abs(U - W_solved(U, index)).max() == 0.0  # copies of one vertex together
    apart, loose = cubist.stylize(mesh.V, mesh.F, max_iterations=20, weld=False)
    assert loose["input"]["merged"] == 0 and loose["input"]["pieces"] == len(mesh.F)
    assert any("triangle soup" in w for w in loose["warnings"])
    assert np.abs(apart - W_solved(apart, index)).max() > 1e-3  # the soup comes apart
    with pytest.raises(cubist.InputError, match="weld"):
        cubist.weld(mesh.V, mesh.F, tolerance=0.5)
    with pytest.raises(cubist.InputError, match="refine"):
        cubist.stylize(mesh.V, mesh.F, refine=9)


def W_solved(U, index):
    """Each vertex replaced by the first copy of its welded vertex."""
    first = np.zeros(index.max() + 1, dtype=int)
    first[index[::-1]] = np.arange(len(index))[::-1]
    return U[first[index]]


def test_a_coarse_box_is_refined_for_the_solve(coarse_box):
    mesh = cubist.read_mesh(coarse_box)
    U, stats = cubist.stylize(mesh.V, mesh.F)
    assert stats["input"]["refinement_levels"] > 0 and len(U) == len(mesh.V)
    as_is, plain_stats = cubist.stylize(mesh.V, mesh.F, refine="off")
    assert plain_stats["input"]["refinement_levels"] == 0
    assert any("coarse" in w for w in plain_stats["warnings"])
    s = cubist.Stylizer(mesh.V, mesh.F, refine=2)
    assert s.input["refinement_levels"] == 2 and s.input["solved_vertices"] > len(mesh.V)
    s.run()
    assert s.positions.shape == mesh.V.shape and s.rotations.shape == (len(mesh.V), 3, 3)


def test_stylizer_steps_to_the_same_result():
    V, F = cubist.sample_mesh("blob", 2)
    U, stats = cubist.stylize(V, F, 0.4)
    s = cubist.Stylizer(V, F.astype(np.int64), lam=0.4)
    first = s.step()
    assert first["iteration"] == 1 and first["energy"] > 0
    s.run()
    assert s.finished and s.converged and s.stop_reason == "reldV"
    assert s.iterations == stats["iterations"] == len(s.history)
    assert np.array_equal(s.positions, U)
    assert s.rotations.shape == (len(V), 3, 3)
    assert np.allclose(np.einsum("nij,nkj->nik", s.rotations, s.rotations), np.eye(3), atol=1e-9)
    e = s.energy()
    assert e["energy"] == pytest.approx(stats["energy"], rel=1e-12)
    assert e["energy"] == pytest.approx(cubist.evaluate_energy(V, F, U, 0.4)["energy"], rel=1e-4)


def test_lambda_per_vertex_and_changed_between_iterations():
    V, F = cubist.sample_mesh("blob", 2)
    uniform, _ = cubist.stylize(V, F, 0.3)
    same, _ = cubist.stylize(V, F, np.full(len(V), 0.3))
    assert np.array_equal(uniform, same)
    half = np.where(V[:, 0] > 0, 0.6, 0.0)
    U, _ = cubist.stylize(V, F, half)
    assert not np.allclose(U, uniform, atol=1e-4)
    s = cubist.Stylizer(V, F, 0.0)
    s.step()
    s.set_lambda(0.3)
    s.run()
    assert s.converged and s.energy()["l1"] > 0


def test_pins_end_at_their_targets():
    V, F = cubist.sample_mesh("blob", 2)
    targets = V[[0, 5]] + [[0.05, 0, 0], [0, 0.05, 0]]
    U, _ = cubist.stylize(V, F, 0.3, pins=[0, 5], pin_targets=targets)
    assert np.array_equal(U[[0, 5]], targets)
    s = cubist.Stylizer(V, F, 0.3)
    s.set_pins([3], V[[3]])
    s.run()
    assert s.pinned[0] == 3 and np.array_equal(s.positions[3], V[3])


def test_orientations_per_vertex_match_global_axes():
    V, F = cubist.sample_mesh("blob", 2)
    c, s = np.cos(0.5), np.sin(0.5)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    rotated, _ = cubist.stylize(V, F, 0.4, axes=R)
    per_vertex, _ = cubist.stylize(V, F, 0.4, orientations=np.repeat(R[None], len(V), axis=0))
    assert np.abs(per_vertex - rotated).max() < 1e-9 * np.ptp(V, axis=0).max()
    upright, _ = cubist.stylize(V, F, 0.4)
    assert np.abs(upright - rotated).max() > 1e-3


def test_mesh_views_and_round_trip(tmp_path):
    V, F = cubist.sample_mesh("torus", 2)
    path = str(tmp_path / "torus.ply")
    cubist.write_mesh(path, V, F)
    mesh = cubist.read_mesh(path)
    assert mesh.format == "ply" and mesh.polygon_count == len(F)
    assert not mesh.V.flags.writeable and not mesh.V.flags.owndata  # a view of the C++ mesh
    assert np.array_equal(mesh.V, V) and np.array_equal(mesh.F, F)
    U, _ = cubist.stylize(mesh.V, mesh.F)
    cubist.write_mesh(str(tmp_path / "cubic.ply"), mesh, U)
    assert np.array_equal(cubist.read_mesh(str(tmp_path / "cubic.ply")).V, U)


def test_bad_input_is_refused_clearly(tmp_path):
    V, F = cubist.sample_mesh("sphere", 1)
    with pytest.raises(TypeError, match="unknown keyword argument 'lamda'"):
        cubist.stylize(V, F, lamda=0.3)
    with pytest.raises(cubist.InputError, match="lambda"):
        cubist.stylize(V, F, -1.0)
    with pytest.raises(cubist.InputError, match="weights: one of auto, cotan"):
        cubist.Stylizer(V, F, weights="uniform")
    with pytest.raises(cubist.InputError):
        cubist.stylize(V, np.where(F == 0, len(V), F))  # an index out of range
    with pytest.raises(cubist.InputError, match="not one of the"):
        cubist.stylize(V, F, pins=[len(V)])
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(ValueError, match="bad.obj:3"):
        cubist.read_mesh(str(bad))
    assert issubclass(cubist.InputError, ValueError)


def test_the_gil_is_released_while_it_computes():
    V, F = cubist.sample_mesh("blob", 5)
    worker = threading.Thread(target=cubist.stylize, args=(V, F), kwargs={"max_iterations": 30})
    ticks = 0
    worker.start()
    start = time.monotonic()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert time.monotonic() - start > 0.05, "too quick to tell"
    assert ticks > 10


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda V, F, d: cubist.write_mesh(str(d / "x.obj"), V, np.array([[0, 1, 10**6]])), "F: face 0 names vertex"),
        (lambda V, F, d: cubist.write_mesh(str(d / "x.stl"), V, np.array([[0, 1, 10**6]])), "F: face 0 names vertex"),
        (lambda V, F, d: cubist.evaluate_energy(V, np.array([[0, 1, 10**6]]), V), "F: face 0 names vertex"),
        (lambda V, F, d: cubist.stylize(V, F.astype(np.int64) + 2**32), "names vertex 4294967"),
        (lambda V, F, d: cubist.stylize(V, F + 0.5), "not whole"),
        (lambda V, F, d: cubist.stylize(V.astype(complex), F), "complex"),
        (lambda V, F, d: cubist.stylize(V, F, threads=100000), "four per core"),
        (lambda V, F, d: cubist.stylize(V, F, lam=np.zeros((3, 3))), "one value per vertex"),
        (lambda V, F, d: cubist.stylize(V, F, lam="x"), "lam"),
        (lambda V, F, d: cubist.stylize(V, F, max_iterations=2**31), "max_iterations"),
        (lambda V, F, d: cubist.stylize(V, F, coarse_levels=-5), "coarse_levels"),
        (lambda V, F, d: cubist.stylize(V, F, coarse_levels=100), "coarse_levels"),
        (lambda V, F, d: cubist.stylize(V, F, pins=[0.5]), "not whole"),
        (lambda V, F, d: cubist.stylize(V, F, axes="x"), "axes"),
        (lambda V, F, d: cubist.Stylizer(V, F).set_pins([0, len(V)], V[:2]), "not one of the"),
        (lambda V, F, d: cubist.write_mesh(str(d / "y.obj"), cubist.read_mesh(str(d / "m.obj")), V[:5]), "U: 5 rows"),
    ],
)
def test_arguments_are_checked_as_the_command_checks_its_inputs(tmp_path, call, message):
    V, F = cubist.sample_mesh("sphere", 2)
    cubist.write_mesh(tmp_path / "m.obj", V, F)
    with pytest.raises(cubist.InputError, match=message) as refused:
        call(V, F, tmp_path)
    assert len(str(refused.value)) < 200  # a short message, never a dump of the arrays
    assert "Unable to cast" not in str(refused.value)
    assert not (tmp_path / "x.obj").exists() and not (tmp_path / "x.stl").exists()


def test_paths_and_formats(tmp_path):
    V, F = cubist.sample_mesh("sphere", 1)
    cubist.write_mesh(tmp_path / "s.glb", V, F)  # a pathlib.Path
    mesh = cubist.read_mesh(pathlib.Path(tmp_path / "s.glb"))
    assert mesh.format == "glb"
    cubist.write_mesh(tmp_path / "s.gltf", mesh, mesh.V)
    assert cubist.read_mesh(tmp_path / "s.gltf").format == "gltf"
    with pytest.raises(cubist.InputError, match="path"):
        cubist.read_mesh(42)


def test_the_library_leaves_signals_to_python(tmp_path):
    V, F = cubist.sample_mesh("sphere", 1)
    cubist.write_mesh(str(tmp_path / "s.obj"), V, F)  # wrote through the atomic writer
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(1)


def test_ctrl_c_stops_a_long_run_promptly():
    script = (
        "import cubist, sys\n"
        "V, F = cubist.sample_mesh('sphere', 6)\n"
        "s = cubist.Stylizer(V, F, tolerance=0, max_iterations=100000, coarse_levels=0)\n"
        "print('running', flush=True)\n"
        "try:\n"
        "    s.run()\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after', s.iterations, flush=True)\n"
        "    sys.exit(7)\n"
    )
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                               env={**os.environ})
    assert process.stdout.readline().strip() == "running"
    time.sleep(1.0)
    sent = time.monotonic()
    process.send_signal(signal.SIGINT)
    out, _ = process.communicate(timeout=30)
    assert process.returncode == 7, out
    assert "interrupted after" in out
    assert time.monotonic() - sent < 2.0  # between iterations, not at the end of the run


def stub_literals():
    """The Literal aliases of the type stubs, by name: {"Weights": [...], ...}."""
    import ast

    stub = pathlib.Path(__file__).resolve().parents[2] / "python" / "cubist" / "__init__.pyi"
    literals = {}
    for node in ast.parse(stub.read_text()).body:
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Subscript):
            if getattr(node.value.value, "id", None) == "Literal":
                elements = node.value.slice.elts if isinstance(node.value.slice, ast.Tuple) else [node.value.slice]
                literals[node.targets[0].id] = [e.value for e in elements]
    return literals


def test_stub_choices_are_the_library_tables():
    literals = stub_literals()
    stub_names = {"weights": "Weights", "anchor": "Anchor", "up": "Up", "style": "StyleName", "format": "Format"}
    assert sorted(cubist.CHOICES) == sorted(stub_names)
    for keyword, alias in stub_names.items():
        assert literals[alias] == cubist.CHOICES[keyword], keyword
    # Every choice is taken, and a name outside the table is refused naming the choices.
    V, F = cubist.sample_mesh("sphere", 1)
    for keyword in ("weights", "anchor", "up", "style"):
        for name in cubist.CHOICES[keyword]:
            cubist.Stylizer(V, F, **{keyword: name})
        with pytest.raises(cubist.InputError, match=keyword):
            cubist.Stylizer(V, F, **{keyword: "nothing"})


def test_formats_from_the_registry(tmp_path):
    V, F = cubist.sample_mesh("sphere", 1)
    for name in cubist.CHOICES["format"]:
        if name == "generated":  # no file's format: what a generator makes
            continue
        path = tmp_path / ("sphere." + name)
        cubist.write_mesh(str(path), V, F)
        assert cubist.read_mesh(str(path)).format == name


def test_levels_is_now_coarse_levels():
    V, F = cubist.sample_mesh("sphere", 1)
    with pytest.raises(TypeError, match="coarse_levels"):
        cubist.stylize(V, F, levels=0)
