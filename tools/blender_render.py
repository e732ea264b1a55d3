"""docs/gallery/blender_suzanne.png: Suzanne (subdivided twice) before and after the add-on's
Cubic Stylize, rendered by Blender's Workbench engine. Run on a display (xvfb-run -a):
    xvfb-run -a blender -b --factory-startup --python tools/blender_render.py -- build/cubist_blender.zip OUT.png
"""

import math
import os
import sys

import bpy

zip_path, out = sys.argv[sys.argv.index("--") + 1 :][:2]
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="cubist_blender")
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)

suzannes = []
for x in (-1.3, 1.3):
    bpy.ops.mesh.primitive_monkey_add(location=(x, 0.0, 0.0))
    obj = bpy.context.active_object
    modifier = obj.modifiers.new("subdivide", "SUBSURF")
    modifier.levels = 2
    bpy.ops.object.modifier_apply(modifier=modifier.name)
    bpy.ops.object.shade_smooth()
    suzannes.append(obj)
bpy.ops.object.select_all(action="DESELECT")
suzannes[1].select_set(True)
bpy.context.view_layer.objects.active = suzannes[1]
bpy.ops.object.cubist_stylize(lam=0.2)

scene = bpy.context.scene
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.shading.light = "STUDIO"
scene.display.shading.color_type = "SINGLE"
scene.display.shading.single_color = (0.8, 0.62, 0.45)
scene.display.shading.show_cavity = True
scene.render.resolution_x, scene.render.resolution_y = 900, 450
scene.render.film_transparent = False
bpy.ops.object.camera_add(location=(0.0, -6.2, 0.9), rotation=(math.radians(82), 0.0, 0.0))
scene.camera = bpy.context.active_object
scene.camera.data.lens = 42
scene.render.filepath = os.path.abspath(out)
bpy.ops.render.render(write_still=True)
print("wrote", out)
sys.stdout.flush()
os._exit(0)
