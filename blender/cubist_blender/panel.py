"""The "Cubist" tab of the 3D view's sidebar: the settings of the scene and the button."""

import bpy

from .operators import OBJECT_OT_cubist_stylize, settings_properties


class VIEW3D_PT_cubist(bpy.types.Panel):
    bl_label = "Cubic Stylize"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Cubist"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.cubist
        obj = context.active_object
        layout.prop(settings, "lam")
        layout.prop(settings, "style")
        if settings.style == "FILE":
            layout.prop(settings, "style_file")
        if settings.style == "CUBE":
            layout.prop(settings, "axis_weights")
        layout.prop(settings, "orientation")
        if settings.orientation == "EULER":
            layout.prop(settings, "orientation_euler")
        elif settings.orientation == "OBJECT":
            layout.prop_search(settings, "orientation_object", context.scene, "objects")
        if obj is not None and obj.type == "MESH":
            layout.prop_search(settings, "lambda_group", obj, "vertex_groups")
            layout.prop_search(settings, "pin_group", obj, "vertex_groups")
            if settings.pin_group:
                if obj.data.shape_keys is not None:
                    layout.prop_search(settings, "target_shape_key", obj.data.shape_keys, "key_blocks")
                layout.prop_search(settings, "target_object", context.scene, "objects")
        layout.prop(settings, "input", expand=True)
        layout.prop(settings, "result", expand=True)
        if settings.result == "SHAPE_KEY":
            layout.prop(settings, "key_name")
        layout.prop(settings, "max_iterations")
        operator = layout.operator(OBJECT_OT_cubist_stylize.bl_idname)
        for name in settings_properties():
            setattr(operator, name, getattr(settings, name))


def register():
    bpy.utils.register_class(VIEW3D_PT_cubist)


def unregister():
    bpy.utils.unregister_class(VIEW3D_PT_cubist)
