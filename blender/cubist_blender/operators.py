"""The operator: OBJECT_OT_cubist_stylize, and the settings the sidebar keeps per scene."""

import bpy
from bpy.props import EnumProperty, FloatProperty, FloatVectorProperty, IntProperty, PointerProperty, StringProperty

from . import solve

STYLES = [
    ("CUBE", "Cube", "Faces turn toward the six directions of a cube"),
    ("OCTAHEDRON", "Octahedron", "Faces turn toward the eight of an octahedron"),
    ("DODECAHEDRON", "Dodecahedron", "Faces turn toward the twelve of a dodecahedron"),
    ("FILE", "Style file", "Face directions from a file, one 'x y z [distance]' line each"),
]
ORIENTATIONS = [
    ("NONE", "Object axes", "The style's axes are the object's own"),
    ("EULER", "Angles", "The style turned by Euler angles (XYZ), as cubist stylize --orientation"),
    ("OBJECT", "From object", "The style turned as another object (an Empty) is: turn it in the viewport"),
]
RESULTS = [
    ("SHAPE_KEY", "Shape key", "The result as a shape key (value 1): blend, animate and compare"),
    ("APPLY", "Apply", "The result written into the mesh"),
]
INPUTS = [
    ("BASE", "Base mesh", "The mesh as stored, before modifiers"),
    ("EVALUATED", "Evaluated", "The mesh with its modifiers applied (they must keep the vertex count)"),
]


def settings_properties():
    """The properties of the operator and of the sidebar's settings, one list for both."""
    return {
        "lam": FloatProperty(name="Cubeness", description="lambda: how cubic", default=0.2, min=0.0, soft_max=2.0),
        "style": EnumProperty(name="Style", items=STYLES, default="CUBE"),
        "style_file": StringProperty(name="Style file", subtype="FILE_PATH"),
        "orientation": EnumProperty(name="Orientation", items=ORIENTATIONS, default="NONE"),
        "orientation_euler": FloatVectorProperty(name="Angles", subtype="EULER", size=3),
        "orientation_object": StringProperty(name="Orientation object", description="The object whose rotation turns the style"),
        "axis_weights": FloatVectorProperty(
            name="Axis weights", description="How strongly each cube axis pulls (cube style)", default=(1.0, 1.0, 1.0),
            min=0.0, size=3,
        ),
        "lambda_group": StringProperty(
            name="Cubeness group", description="Vertex group whose weights scale the cubeness (weight paint it)"
        ),
        "pin_group": StringProperty(name="Pin group", description="Vertices in this group (weight > 0) are held"),
        "target_shape_key": StringProperty(name="Target shape key", description="Where pinned vertices are moved"),
        "target_object": StringProperty(name="Target object", description="A mesh whose positions move the pins"),
        "result": EnumProperty(name="Result", items=RESULTS, default="SHAPE_KEY"),
        "key_name": StringProperty(name="Shape key", default="Cubic"),
        "input": EnumProperty(name="Input", items=INPUTS, default="BASE"),
        "max_iterations": IntProperty(name="Iteration limit", description="0: the library's", default=0, min=0),
        "threads": IntProperty(name="Threads", description="0: all cores", default=0, min=0),
    }


def targets(context):
    """The mesh objects to stylize: the selected ones, the active one first."""
    active = context.active_object
    chosen = [active] if active is not None and active.type == "MESH" else []
    chosen += [o for o in context.selected_objects if o.type == "MESH" and o is not active]
    return chosen


class OBJECT_OT_cubist_stylize(bpy.types.Operator):
    """Cubic stylization (Liu and Jacobson 2019) of the selected mesh objects"""

    bl_idname = "object.cubist_stylize"
    bl_label = "Cubic Stylize"
    bl_options = {"REGISTER", "UNDO"}
    __annotations__ = settings_properties()

    @classmethod
    def poll(cls, context):
        return context.mode == "OBJECT" and bool(targets(context))

    def execute(self, context):
        depsgraph = context.evaluated_depsgraph_get()
        done = []
        for obj in targets(context):
            try:
                V, F, lam, keywords = solve.solve_inputs(obj, self, depsgraph)
                U, stats = solve.stylize(obj.name, V, F, lam, keywords)
            except (solve.StylizeError, solve.cubist.InputError) as error:
                self.report({"ERROR"}, f"{obj.name}: {error}")
                return {"CANCELLED"}
            solve.write_result(obj, U, self.result, self.key_name)
            for warning in stats["warnings"]:
                self.report({"WARNING"}, f"{obj.name}: {warning}")
            done.append(f"{obj.name} ({stats['iterations']} iterations)")
        self.report({"INFO"}, "cubist: " + ", ".join(done))
        return {"FINISHED"}

    def invoke(self, context, event):
        # From the UI: the active object's solve on a thread, progress in the status bar, Esc
        # cancels; every other selected object, and the redo panel's runs, go through execute().
        chosen = targets(context)
        if len(chosen) != 1:
            return self.execute(context)
        self.obj = chosen[0]
        try:
            V, F, lam, keywords = solve.solve_inputs(self.obj, self, context.evaluated_depsgraph_get())
        except (solve.StylizeError, solve.cubist.InputError) as error:
            self.report({"ERROR"}, f"{self.obj.name}: {error}")
            return {"CANCELLED"}
        self.job = solve.SolveJob(self.obj.name, V, F, lam, keywords)
        self.job.start()
        solve.running = self.job
        wm = context.window_manager
        self.cap = self.max_iterations or 1000
        wm.progress_begin(0, self.cap)
        self.timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self.job.cancel()
            self.job.join()
            self.finish(context)
            self.report({"INFO"}, f"cubist: cancelled; {self.obj.name} is as it was")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        context.window_manager.progress_update(min(self.job.iteration, self.cap))
        context.workspace.status_text_set(
            f"cubist: {self.obj.name}, iteration {self.job.iteration}, reldV {self.job.reldV:.2e} (Esc cancels)"
        )
        if self.job.is_alive():
            return {"RUNNING_MODAL"}
        self.finish(context)
        if self.job.error is not None:
            self.report({"ERROR"}, f"{self.obj.name}: {self.job.error}")
            return {"CANCELLED"}
        U, stats = self.job.result
        solve.write_result(self.obj, U, self.result, self.key_name)
        for warning in stats["warnings"]:
            self.report({"WARNING"}, f"{self.obj.name}: {warning}")
        self.report({"INFO"}, f"cubist: {self.obj.name} ({stats['iterations']} iterations)")
        return {"FINISHED"}

    def finish(self, context):
        solve.running = None
        wm = context.window_manager
        wm.event_timer_remove(self.timer)
        wm.progress_end()
        context.workspace.status_text_set(None)


class CubistSettings(bpy.types.PropertyGroup):
    """The sidebar's settings, kept with the scene; the button passes them to the operator."""

    __annotations__ = settings_properties()


def menu_entry(self, context):
    self.layout.separator()
    self.layout.operator(OBJECT_OT_cubist_stylize.bl_idname)


classes = (OBJECT_OT_cubist_stylize, CubistSettings)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.cubist = PointerProperty(type=CubistSettings)
    bpy.types.VIEW3D_MT_object.append(menu_entry)


def unregister():
    bpy.types.VIEW3D_MT_object.remove(menu_entry)
    del bpy.types.Scene.cubist
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
