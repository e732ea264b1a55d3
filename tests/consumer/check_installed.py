"""The installed cubist package, imported from the prefix given: it must be that one, and work."""
import os
import sys

site = sys.argv[1]
sys.path.insert(0, site)
import cubist  # noqa: E402

assert os.path.realpath(cubist.__file__).startswith(os.path.realpath(site)), cubist.__file__
V, F = cubist.sample_mesh("blob", 2)
U, stats = cubist.stylize(V, F, 0.4, threads=1)
assert stats["converged"] and U.shape == V.shape, stats
print("installed cubist", cubist.__version__, "from", cubist.__file__, stats["iterations"], "iterations")
