"""Cubic stylization (Liu and Jacobson 2019) inside Blender: the Object menu's "Cubic Stylize"
and the 3D view sidebar's "Cubist" tab, on the active mesh object and each selected one.

Scriptable: bpy.ops.object.cubist_stylize(lam=0.2, style='CUBE', lambda_group='',
pin_group='', result='SHAPE_KEY'). The solve is cubist's Python module, bundled in the add-on's
zip (build/cubist_blender.zip) or found on sys.path.
"""

bl_info = {
    "name": "Cubist: cubic stylization",
    "author": "cubist",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Object > Cubic Stylize, View3D > Sidebar > Cubist",
    "description": "Turns a mesh into the style of a cubic sculpture, keeping its details, as a shape key",
    "doc_url": "https://github.com/cubist/cubist#blender",
    "category": "Mesh",
}

if "bpy" in locals():  # Blender's "Reload Scripts": take the edited files
    import importlib

    importlib.reload(solve)  # noqa: F821
    importlib.reload(operators)  # noqa: F821
    importlib.reload(panel)  # noqa: F821
else:
    from . import operators, panel, solve  # noqa: F401

import bpy  # noqa: E402,F401


def register():
    operators.register()
    panel.register()


def unregister():
    panel.unregister()
    operators.unregister()
