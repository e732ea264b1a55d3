"""cubist's Python module: the copy bundled in the add-on's zip, else one on sys.path."""

try:
    from . import cubist  # noqa: F401  the zip's copy, built for this Blender's Python
    from .cubist import style_file  # noqa: F401
except ImportError as bundled:
    try:
        import cubist  # noqa: F401
        from cubist import style_file  # noqa: F401
    except ImportError:
        raise ImportError(
            "cubist's Python module is neither in the add-on nor on sys.path: install the add-on from "
            "build/cubist_blender.zip, built with the Python this Blender runs ("
            + str(bundled)
            + ")"
        ) from None
