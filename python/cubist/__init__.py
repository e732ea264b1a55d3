"""Cubic stylization of triangle meshes (Liu and Jacobson 2019).

    import cubist
    mesh = cubist.read_mesh("bunny.obj")
    U, stats = cubist.stylize(mesh.V, mesh.F, lam=0.2)
    cubist.write_mesh("bunny_cubic.obj", mesh, U)

stylize() runs what `cubist stylize` runs on a file: the vertices that share a position welded
(an STL's soup, a glTF's seams), a coarse mesh refined for the solve, U one row per vertex of V.

Arrays are numpy: V and U float64 #V x 3, F integer #F x 3 (0-based). Every call that computes
releases the GIL.
"""

from ._cubist import (
    CHOICES,
    InputError,
    InternalError,
    Mesh,
    Stylizer,
    __version__,
    euler_axes,
    evaluate_energy,
    read_mesh,
    sample_mesh,
    stylize,
    weld,
    write_mesh,
)

__all__ = [
    "CHOICES",
    "InputError",
    "InternalError",
    "Mesh",
    "Stylizer",
    "__version__",
    "euler_axes",
    "evaluate_energy",
    "read_mesh",
    "sample_mesh",
    "stylize",
    "weld",
    "write_mesh",
]
