"""The add-on's overhead against cubist.stylize on the same arrays, on Suzanne subdivided to
about 126k vertices (printed, not asserted: the machines are shared). Run:
    blender -b --factory-startup --python tools/blender_bench.py -- build/cubist_blender.zip [LEVELS]
"""

import os
import sys
import time

import bpy
import numpy as np

arguments = sys.argv[sys.argv.index("--") + 1 :]
bpy.ops.preferences.addon_install(filepath=arguments[0], overwrite=True)
bpy.ops.preferences.addon_enable(module="cubist_blender")
from cubist_blender import solve  # noqa: E402

levels = int(arguments[1]) if len(arguments) > 1 else 4
bpy.ops.mesh.primitive_monkey_add()
obj = bpy.context.active_object
modifier = obj.modifiers.new("subdivide", "SUBSURF")
modifier.levels = levels
bpy.ops.object.modifier_apply(modifier=modifier.name)
group = obj.vertex_groups.new(name="cubeness")
group.add(list(range(len(obj.data.vertices))), 1.0, "REPLACE")

for lambda_group in ("", "cubeness"):
    solve.warm_start.keep(None, None, None)
    start = time.perf_counter()
    bpy.ops.object.cubist_stylize(lam=0.2, lambda_group=lambda_group, key_name="Cubic" + lambda_group)
    operator = time.perf_counter() - start
    start = time.perf_counter()
    V, F = solve.mesh_arrays(obj.data)
    lam = 0.2 * np.ones(len(V)) if lambda_group else 0.2
    gather = time.perf_counter() - start
    start = time.perf_counter()
    U, stats = solve.cubist.stylize(V, F, lam)
    module = time.perf_counter() - start
    print(
        f"{len(V)} vertices{' with a cubeness group' if lambda_group else ''}: operator {operator:.2f} s, "
        f"cubist.stylize {module:.2f} s ({stats['iterations']} iterations), arrays out of Blender "
        f"{gather * 1e3:.0f} ms; overhead {100 * (operator / module - 1):+.1f}%"
    )
sys.stdout.flush()
os._exit(0)
