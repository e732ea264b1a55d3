"""The Blender add-on in a real Blender, installed from the built zip.

Run by tests/blender/run.sh (ctest `blender`) with a window on a virtual display, so that undo
and the modal operator's events run as they do for a user (Esc is simulated):
    xvfb-run -a blender --factory-startup --enable-event-simulate --python tests/blender/test_addon.py -- ZIP
"""

import math
import os
import sys
import tempfile
import traceback

import bpy
import numpy as np

zip_path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="cubist_blender")
from cubist_blender import solve  # noqa: E402  (installed just above)

cubist = solve.cubist


def fresh_suzanne(levels=2):
    """Suzanne subdivided `levels` times: quads (n-gons for the solve), three pieces, UVs."""
    bpy.ops.object.select_all(action="SELECT")
    bpy.ops.object.delete()
    bpy.ops.mesh.primitive_monkey_add()
    obj = bpy.context.active_object
    modifier = obj.modifiers.new("subdivide", "SUBSURF")
    modifier.levels = levels
    bpy.ops.object.modifier_apply(modifier=modifier.name)
    return obj


def arrays(mesh):
    return solve.mesh_arrays(mesh)


def key_positions(obj, name="Cubic"):
    block = obj.data.shape_keys.key_blocks[name]
    co = np.empty(len(block.data) * 3, dtype=np.float32)
    block.data.foreach_get("co", co)
    return co.reshape(-1, 3)


def vertex_positions(obj):
    co = np.empty(len(obj.data.vertices) * 3, dtype=np.float32)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def face_cubeness(V, F):
    """Per triangle |n|_1 of its unit normal (1 on a cube's faces, up to sqrt 3)."""
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    area = np.linalg.norm(n, axis=1)
    return np.abs(n / area[:, None]).sum(axis=1), area


def set_group(obj, name, weights):
    group = obj.vertex_groups.get(name) or obj.vertex_groups.new(name=name)
    for value in sorted(set(weights)):
        indices = [i for i, w in enumerate(weights) if w == value]
        group.add(indices, value, "REPLACE")
    return group


def test_result_is_a_shape_key_equal_to_the_module_bit_for_bit():
    obj = fresh_suzanne()
    V, F = arrays(obj.data)
    polygons_before = [tuple(p.vertices) for p in obj.data.polygons]
    assert bpy.ops.object.cubist_stylize(lam=0.2, style="CUBE", lambda_group="", pin_group="", result="SHAPE_KEY") == {
        "FINISHED"
    }
    keys = [k.name for k in obj.data.shape_keys.key_blocks]
    assert keys == ["Basis", "Cubic"] and obj.data.shape_keys.key_blocks["Cubic"].value == 1.0
    U, stats = cubist.stylize(V, F, 0.2, style="cube")  # 0.2 exactly, as typed, not Blender's float 0.200000003
    assert np.array_equal(key_positions(obj), U.astype(np.float32))
    rest = cubist.evaluate_energy(V, F, V)["cubeness"]
    after = cubist.evaluate_energy(V, F, U.astype(np.float64))["cubeness"]
    print(f"cubeness {rest:.4f} -> {after:.4f}, {len(V)} vertices, {stats['iterations']} iterations")
    assert after < rest - 0.05
    # The mesh itself is untouched: its positions, its polygons (never triangulated).
    assert np.array_equal(vertex_positions(obj), V.astype(np.float32))
    assert [tuple(p.vertices) for p in obj.data.polygons] == polygons_before


def test_a_cubeness_group_of_weight_zero_keeps_its_region():
    obj = fresh_suzanne()
    V, F = arrays(obj.data)
    right = V[:, 0] > 0.0
    set_group(obj, "cubeness", [1.0 if r else 0.0 for r in right])
    assert bpy.ops.object.cubist_stylize(lam=0.4, lambda_group="cubeness") == {"FINISHED"}
    U = key_positions(obj).astype(np.float64)
    expected, _ = cubist.stylize(V, F, 0.4 * right.astype(np.float64))
    assert np.array_equal(U.astype(np.float32), expected.astype(np.float32))
    before, area = face_cubeness(V, F)
    after, _ = face_cubeness(U, F)
    on_right = right[F].all(axis=1)
    on_left = (~right[F]).all(axis=1)
    gain_right = np.average(before[on_right] - after[on_right], weights=area[on_right])
    gain_left = np.average(before[on_left] - after[on_left], weights=area[on_left])
    print(f"cubeness gained: weight 1 side {gain_right:.4f}, weight 0 side {gain_left:.4f}")
    assert gain_right > 0.05 and abs(gain_left) < 0.25 * gain_right


def test_pinned_vertices_end_exactly_at_rest_and_targets_move_them():
    obj = fresh_suzanne()
    V, F = arrays(obj.data)
    top = V[:, 2] > V[:, 2].max() - 0.1
    set_group(obj, "pins", [1.0 if t else 0.0 for t in top])
    assert bpy.ops.object.cubist_stylize(lam=0.3, pin_group="pins") == {"FINISHED"}
    U = key_positions(obj)
    assert np.array_equal(U[top], V[top].astype(np.float32))
    assert np.abs(U[~top] - V[~top]).max() > 1e-3
    # Targets from a shape key: the pins moved up by 0.1.
    raised = obj.shape_key_add(name="Raised", from_mix=False)
    co = vertex_positions(obj).copy()
    co[top, 2] += 0.1
    raised.data.foreach_set("co", co.ravel())
    assert bpy.ops.object.cubist_stylize(lam=0.3, pin_group="pins", target_shape_key="Raised", key_name="Moved") == {
        "FINISHED"
    }
    assert np.abs(key_positions(obj, "Moved")[top] - co[top]).max() < 1e-6
    # The other shape keys are as they were.
    assert np.array_equal(key_positions(obj, "Raised"), co)


def test_uvs_materials_groups_and_other_keys_stay_byte_identical():
    obj = fresh_suzanne()
    mesh = obj.data
    for name in ("Red", "Blue"):
        mesh.materials.append(bpy.data.materials.new(name))
    indices = np.array([i % 2 for i in range(len(mesh.polygons))], dtype=np.int32)
    mesh.polygons.foreach_set("material_index", indices)
    set_group(obj, "kept", [0.5] * len(mesh.vertices))

    def snapshot():
        uv = np.empty(len(mesh.loops) * 2, dtype=np.float32)
        mesh.uv_layers.active.data.foreach_get("uv", uv)
        material = np.empty(len(mesh.polygons), dtype=np.int32)
        mesh.polygons.foreach_get("material_index", material)
        loops = np.empty(len(mesh.loops), dtype=np.int32)
        mesh.loops.foreach_get("vertex_index", loops)
        weights = [g.weight for v in mesh.vertices for g in v.groups]
        return uv.tobytes(), material.tobytes(), loops.tobytes(), weights, [m.name for m in mesh.materials]

    before = snapshot()
    assert bpy.ops.object.cubist_stylize(lam=0.2) == {"FINISHED"}
    assert snapshot() == before
    assert bpy.ops.object.cubist_stylize(lam=0.2, result="APPLY") == {"FINISHED"}
    assert snapshot() == before


def test_an_empty_turns_the_style_as_the_orientation_option_does():
    obj = fresh_suzanne()
    V, F = arrays(obj.data)
    bpy.ops.object.empty_add()
    empty = bpy.context.active_object
    empty.rotation_euler = (math.radians(30), 0.0, math.radians(45))
    bpy.context.view_layer.update()
    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.object.cubist_stylize(orientation="OBJECT", orientation_object=empty.name) == {"FINISHED"}
    from_object = key_positions(obj).copy()
    # cubist stylize --orientation 30 0 45 (R = Rz Ry Rx), at the angles as Blender keeps them.
    a, c = (float(np.float32(math.radians(angle))) for angle in (30, 45))
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
    axes = solve.euler_rotation(np.array([a, 0.0, c]))
    assert np.abs(axes - rz @ rx).max() < 1e-15
    U, _ = cubist.stylize(V, F, 0.2, axes=axes)
    # The same turn by angles: the module's result bit for bit.
    assert bpy.ops.object.cubist_stylize(orientation="EULER", orientation_euler=empty.rotation_euler) == {"FINISHED"}
    assert np.array_equal(key_positions(obj), U.astype(np.float32))
    plain, _ = cubist.stylize(V, F, 0.2)
    assert np.abs(U - plain).max() > 1e-2
    # The Empty's matrix is single precision: its rotation is the angles' to 1e-8, and the result
    # the module's for that rotation bit for bit (a solve this non-convex moves visibly under a
    # 1e-9 turn, so the two results are not compared with each other).
    settings = bpy.context.scene.cubist
    settings.orientation, settings.orientation_object = "OBJECT", empty.name
    _, _, _, keywords = solve.solve_inputs(obj, settings)
    assert np.abs(keywords["axes"] - axes).max() < 1e-7
    U_object, _ = cubist.stylize(V, F, 0.2, axes=keywords["axes"])
    assert np.array_equal(from_object, U_object.astype(np.float32))


def test_undo_restores_the_mesh():
    obj = fresh_suzanne()
    bpy.ops.ed.undo_push(message="before stylize")
    before = vertex_positions(obj).copy()
    # As a click runs it: with an undo step (a script's call pushes none unless asked).
    assert bpy.ops.object.cubist_stylize("EXEC_DEFAULT", True, lam=0.2, result="APPLY") == {"FINISHED"}
    after = vertex_positions(obj).copy()
    assert np.abs(after - before).max() > 1e-3
    bpy.ops.ed.undo()
    assert np.array_equal(vertex_positions(bpy.data.objects["Suzanne"]), before)
    bpy.ops.ed.redo()
    assert np.array_equal(vertex_positions(bpy.data.objects["Suzanne"]), after)


def test_redo_with_another_lambda_starts_warm():
    obj = fresh_suzanne()
    V, F = arrays(obj.data)
    solve.warm_start.keep(None, None, None)
    assert bpy.ops.object.cubist_stylize(lam=0.2) == {"FINISHED"}
    warm_stylizer = solve.warm_start.stylizer
    first = warm_stylizer.iterations
    assert bpy.ops.object.cubist_stylize(lam=0.3) == {"FINISHED"}
    assert solve.warm_start.stylizer is warm_stylizer
    warm = warm_stylizer.iterations - first
    cold, stats = cubist.stylize(V, F, 0.3)
    print(f"lambda 0.2 -> 0.3: {warm} iterations warm, {stats['iterations']} cold")
    assert warm < stats["iterations"]
    e_warm = cubist.evaluate_energy(V, F, key_positions(obj).astype(np.float64), 0.3)["energy"]
    e_cold = cubist.evaluate_energy(V, F, cold, 0.3)["energy"]
    print(f"energy at lambda 0.3: warm {e_warm:.6f}, cold {e_cold:.6f}")
    assert abs(e_warm - e_cold) < 1e-2 * e_cold


def test_a_solve_on_its_thread_reports_progress_and_cancels():
    obj = fresh_suzanne(3)
    V, F = arrays(obj.data)
    solve.warm_start.keep(None, None, None)
    job = solve.SolveJob(obj.name, V, F, 0.2, {"coarse_levels": 0, "anderson": 0})
    job.start()
    while job.iteration < 2 and job.is_alive():
        job.join(0.01)
    assert job.iteration >= 2 and job.is_alive()
    job.cancel()
    job.join()
    assert job.result is None and job.error is None
    assert obj.data.shape_keys is None  # nothing written


def test_bad_settings_are_refused_with_the_reason():
    fresh_suzanne(1)
    for settings, reason in [
        ({"lambda_group": "missing"}, "no vertex group 'missing'"),
        ({"style": "FILE", "style_file": "/nonexistent/style.txt"}, "style.txt"),
        ({"orientation": "OBJECT", "orientation_object": "Nothing"}, "no object 'Nothing'"),
    ]:
        try:
            bpy.ops.object.cubist_stylize(**settings)
        except RuntimeError as error:
            assert reason in str(error), str(error)
        else:
            raise AssertionError(f"{settings} was accepted")
    with tempfile.NamedTemporaryFile("w", suffix=".txt") as style:
        style.write("1 0 0\n0 1 0\n0 0 1 1.2\n")
        style.flush()
        assert bpy.ops.object.cubist_stylize(style="FILE", style_file=style.name) == {"FINISHED"}


def modal_runs():
    """The operator as a click runs it: on its thread, Esc cancelling one run, the next one
    finishing. A generator: each yield gives Blender's event loop the seconds until the next look."""
    obj = fresh_suzanne(3)
    V, F = arrays(obj.data)
    solve.warm_start.keep(None, None, None)
    window = bpy.context.window_manager.windows[0]
    # The run to cancel must outlast the time the Esc takes to reach the operator. At lambda 0.2
    # on all cores that was 70 of the 243 iterations on a loaded 2-core machine, and all of them
    # with two test suites on it (the run finished first). At lambda 1 (more iterations) on one
    # thread (each slower), Blender's own thread keeps a core: the Esc came at iteration 18.
    with bpy.context.temp_override(window=window, area=None):
        assert bpy.ops.object.cubist_stylize("INVOKE_DEFAULT", lam=1.0, threads=1) == {"RUNNING_MODAL"}
    while solve.running is None or solve.running.iteration < 2:
        yield 0.02
    job = solve.running
    window.event_simulate(type="ESC", value="PRESS")
    window.event_simulate(type="ESC", value="RELEASE")
    while solve.running is not None:
        yield 0.02
    assert job.cancelled and job.result is None
    assert obj.data.shape_keys is None  # cancelled: the object as it was
    print(f"cancelled at iteration {job.iteration}")
    with bpy.context.temp_override(window=window):
        assert bpy.ops.object.cubist_stylize("INVOKE_DEFAULT", lam=0.2) == {"RUNNING_MODAL"}
    while solve.running is not None:
        yield 0.05
    U, stats = cubist.stylize(V, F, 0.2)
    assert np.array_equal(key_positions(obj), U.astype(np.float32))
    print(f"modal run: {stats['iterations']} iterations, the module's result bit for bit")


failures = 0
for name, test in list(globals().items()):
    if name.startswith("test_") and callable(test):
        try:
            test()
            print(f"PASS {name}")
        except Exception:
            failures += 1
            traceback.print_exc()
            print(f"FAIL {name}")

steps = modal_runs()


def next_step():
    global failures
    try:
        return next(steps)
    except StopIteration:
        print("PASS modal_runs")
    except Exception:
        failures += 1
        traceback.print_exc()
        print("FAIL modal_runs")
    print(f"blender add-on: {failures} failed")
    sys.stdout.flush()
    os._exit(1 if failures else 0)  # Blender's own exit code says nothing of the script


bpy.app.timers.register(next_step, first_interval=0.1)
