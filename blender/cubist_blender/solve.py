"""What the operator does, apart from Blender's UI: arrays out of a mesh object, the controls
from its vertex groups, shape keys and an Empty, the solve (on a thread of its own when asked),
the result into a shape key or the mesh.

Arrays cross with foreach_get/foreach_set. Vertex groups have no such access in Blender's API,
so a group's weights are read with one pass over the vertices; only when a group is named.
"""

import hashlib
import threading

import numpy as np

from .module import cubist

STYLE_NAMES = {"CUBE": "cube", "OCTAHEDRON": "octahedron", "DODECAHEDRON": "dodecahedron"}


class StylizeError(Exception):
    """A problem with the object or the settings, told to the user as it is."""


def mesh_arrays(mesh):
    """(V, F): float64 positions and int32 triangles (Blender's loop triangles: n-gons split for
    the solve, the mesh itself untouched)."""
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    mesh.calc_loop_triangles()
    tris = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", tris)
    return co.reshape(-1, 3).astype(np.float64), tris.reshape(-1, 3)


def shape_key_positions(mesh, name):
    keys = mesh.shape_keys
    block = keys.key_blocks.get(name) if keys else None
    if block is None:
        raise StylizeError(f"{mesh.name} has no shape key '{name}'")
    co = np.empty(len(block.data) * 3, dtype=np.float32)
    block.data.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def group_weights(obj, name):
    """One weight per vertex, 0 where the vertex is not in the group."""
    group = obj.vertex_groups.get(name)
    if group is None:
        raise StylizeError(f"{obj.name} has no vertex group '{name}'")
    index = group.index
    weights = np.zeros(len(obj.data.vertices))
    for v in obj.data.vertices:
        for g in v.groups:
            if g.group == index:
                weights[v.index] = g.weight
                break
    return weights


def bpy_path(path):
    """A path as Blender's file fields give it ('//' relative to the .blend file), absolute."""
    import bpy

    return bpy.path.abspath(path)


def exact(value):
    """A float property's value as the user typed it: Blender keeps them in single precision
    (0.2 is 0.200000003), cubist's command line and Python in double."""
    return float(repr(np.float32(value)))


def rotation_of(matrix):
    """The rotation part of an object's matrix in double precision (the nearest rotation: scale
    and single-precision rounding taken out, a mirroring refused)."""
    m = np.array(matrix.to_3x3(), dtype=np.float64)
    u, _, vt = np.linalg.svd(m)
    if np.linalg.det(u @ vt) < 0:
        raise StylizeError("a mirrored object (negative scale) has no rotation to turn the style by")
    return u @ vt


def euler_rotation(angles):
    """Rz Ry Rx of angles in radians (Blender's XYZ Euler, cubist stylize --orientation), in double."""
    (cx, cy, cz), (sx, sy, sz) = np.cos(angles), np.sin(angles)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def solve_inputs(obj, settings, depsgraph=None):
    """(V, F, lam, keywords) for cubist.stylize from an object and the operator's settings (any
    object with the operator's property names)."""
    mesh = obj.data
    if settings.input == "EVALUATED":
        evaluated = obj.evaluated_get(depsgraph)
        temporary = evaluated.to_mesh()
        try:
            V, F = mesh_arrays(temporary)
        finally:
            evaluated.to_mesh_clear()
        if len(V) != len(mesh.vertices):
            raise StylizeError(
                f"{obj.name}: its modifiers change the vertex count ({len(mesh.vertices)} -> {len(V)}); "
                "apply them first, or stylize the base mesh"
            )
    else:
        V, F = mesh_arrays(mesh)
    if len(F) == 0:
        raise StylizeError(f"{obj.name} has no faces")
    keywords = {}
    lam = exact(settings.lam)
    if settings.lambda_group:
        lam = lam * group_weights(obj, settings.lambda_group)
    if settings.style == "FILE":
        if not settings.style_file:
            raise StylizeError("style 'file' needs a style file")
        from .module import style_file

        keywords["style"] = style_file.read_style(bpy_path(settings.style_file))
    else:
        keywords["style"] = STYLE_NAMES[settings.style]
        if settings.style == "CUBE" and tuple(settings.axis_weights) != (1.0, 1.0, 1.0):
            keywords["axis_weights"] = np.array([exact(w) for w in settings.axis_weights])
    if settings.orientation == "EULER":
        keywords["axes"] = euler_rotation(np.array(settings.orientation_euler, dtype=np.float64))
    elif settings.orientation == "OBJECT":
        import bpy

        turned = bpy.data.objects.get(settings.orientation_object)
        if turned is None:
            raise StylizeError(f"no object '{settings.orientation_object}' to take the orientation from")
        # The other object's axes, seen from this object's own frame (where V lives).
        keywords["axes"] = rotation_of(obj.matrix_world).T @ rotation_of(turned.matrix_world)
    if settings.pin_group:
        pins = np.flatnonzero(group_weights(obj, settings.pin_group) > 0.0).astype(np.int64)
        if len(pins) == 0:
            raise StylizeError(f"vertex group '{settings.pin_group}' has no vertex with a weight above 0")
        keywords["pins"] = pins
        if settings.target_shape_key:
            keywords["pin_targets"] = shape_key_positions(mesh, settings.target_shape_key)[pins]
        elif settings.target_object:
            import bpy

            other = bpy.data.objects.get(settings.target_object)
            if other is None or other.type != "MESH" or len(other.data.vertices) != len(V):
                raise StylizeError(f"'{settings.target_object}' is not a mesh object with {len(V)} vertices")
            targets, _ = mesh_arrays(other.data)
            keywords["pin_targets"] = targets[pins]
    if settings.max_iterations > 0:
        keywords["max_iterations"] = int(settings.max_iterations)
    if settings.threads > 0:
        keywords["threads"] = int(settings.threads)
    return V, F, lam, keywords


def write_result(obj, U, result, key_name):
    """U into the shape key `key_name` (made, with a basis, if missing; value 1) or into the mesh
    itself ('APPLY': the basis key too, where the mesh has keys)."""
    mesh = obj.data
    flat = np.ascontiguousarray(U, dtype=np.float32).ravel()
    if result == "SHAPE_KEY":
        if mesh.shape_keys is None:
            obj.shape_key_add(name="Basis", from_mix=False)
        block = mesh.shape_keys.key_blocks.get(key_name) or obj.shape_key_add(name=key_name, from_mix=False)
        block.data.foreach_set("co", flat)
        block.value = 1.0
    else:
        mesh.vertices.foreach_set("co", flat)
        if mesh.shape_keys is not None:
            mesh.shape_keys.reference_key.data.foreach_set("co", flat)
    mesh.update()


class WarmStart:
    """The last solve, kept so that the redo panel's next run, when only lambda changed,
    continues from it (set_lambda on the converged solver) instead of starting again."""

    def __init__(self):
        self.key, self.lam, self.stylizer = None, None, None

    @staticmethod
    def key_of(name, V, F, lam, keywords):
        digest = hashlib.blake2b(V.tobytes())
        digest.update(F.tobytes())
        for k, v in sorted(keywords.items(), key=lambda item: item[0]):
            digest.update(k.encode())
            digest.update(_frozen(v))
        return (name, np.ndim(lam), digest.hexdigest())

    def take(self, key):
        return self.stylizer if key == self.key else None

    def same_lambda(self, lam):
        return np.array_equal(np.asarray(lam), np.asarray(self.lam))

    def keep(self, key, lam, stylizer):
        self.key, self.lam, self.stylizer = key, lam, stylizer


def _frozen(value):
    """Bytes that tell one keyword's value from another."""
    if isinstance(value, tuple):
        return b"|".join(_frozen(v) for v in value)
    if isinstance(value, (list, np.ndarray)):
        return np.asarray(value, dtype=np.float64).tobytes()
    return repr(value).encode()


warm_start = WarmStart()


def stylize(name, V, F, lam, keywords, warm=True, job=None):
    """Runs the solve to the end (or until `job` is cancelled); returns (U, stats) or None when
    cancelled. With `warm`, a solver kept from the last run on the same mesh and settings but
    another lambda continues from where it stopped."""
    key = WarmStart.key_of(name, V, F, lam, keywords)
    s = warm_start.take(key) if warm else None
    if s is not None:
        if not warm_start.same_lambda(lam):  # the same lambda again (an undo, then redo): the same result
            s.set_lambda(lam)
    else:
        s = cubist.Stylizer(V, F, lam, **keywords)
    while not s.finished:
        if job is not None and job.cancelled:
            return None
        record = s.step()
        if job is not None:
            job.iteration, job.reldV = record["iteration"], record["reldV"]
    if warm:
        warm_start.keep(key, lam, s)
    return s.positions, {"iterations": s.iterations, "converged": s.converged, "warnings": s.warnings}


running = None  # the SolveJob of the operator running on its thread, if any


class SolveJob(threading.Thread):
    """stylize() on a thread (the module releases the GIL while it computes), so Blender's window
    stays alive; `iteration` and `reldV` show how far it is, cancel() stops it at the next
    iteration."""

    def __init__(self, name, V, F, lam, keywords):
        super().__init__(daemon=True)
        self.arguments = (name, V, F, lam, keywords)
        self.iteration, self.reldV = 0, float("nan")
        self.cancelled = False
        self.result, self.error = None, None

    def run(self):
        try:
            self.result = stylize(*self.arguments, job=self)
        except Exception as error:  # told to the user by the operator, on Blender's thread
            self.error = error

    def cancel(self):
        self.cancelled = True
