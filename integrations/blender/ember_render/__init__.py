"""ember for Blender: renders the open .blend's volume with ember (a renderer for emissive volumes)
and loads the result as an image. Plain Python; Blender 3.4 (Debian 12's) and later.

Render > ember (Properties editor, Render tab): the ember executable, the output EXR and the
samples, and "Render with ember". The export (export.py) writes ember's scene JSON for the active
camera and the scene's volume object with its Principled Volume (volume.convention "blender": the
picture Cycles renders), runs `ember render SCENE.json -o OUT.exr --progress-lines`, shows its
progress in the status bar, and loads OUT.exr into an image "ember: <scene>".

Headless: blender -b FILE.blend --python-expr "import ember_render; ember_render.render_blend(...)"
(see render_blend below; tests/blender/addon_test.py runs it).
"""
import json
import os
import shutil
import subprocess
import tempfile

import bpy

from . import export

bl_info = {
    "name": "ember",
    "author": "ember developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Render > ember",
    "description": "Render volumes (fire, explosions, smoke) with ember, as Cycles renders them",
    "category": "Render",
}


def _prefs_executable(context):
    addon = context.preferences.addons.get(__name__)
    path = addon.preferences.executable if addon else ""
    return path or os.environ.get("EMBER") or shutil.which("ember") or ""


def _paths(scene, out):
    out = bpy.path.abspath(out) if out else os.path.join(tempfile.gettempdir(), "ember-%s.exr" % scene.name)
    return out, out + ".scene.json"


def write_scene(scene, out="", spp=None, seed=None):
    """Exports `scene` next to OUT (OUT.scene.json); returns (json path, out path). ExportError on anything
    that cannot be mapped, before anything is written."""
    d = export.scene_dict(scene, spp=spp, seed=seed)
    out, path = _paths(scene, out)
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(d, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)
    return path, out


def start_render(executable, scene_json, out):
    if not executable or not os.path.exists(executable):
        raise export.ExportError("the ember executable is not set or not found (%r): set it in the add-on's preferences, "
                                 "or EMBER" % executable)
    cmd = [executable, "render", scene_json, "-o", out, "--progress-lines", "--no-preview"]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)


def parse_progress(line):
    """'progress DONE TARGET SECONDS' -> fraction in [0, 1], or None."""
    p = line.split()
    if len(p) == 4 and p[0] == "progress":
        try:
            done, target = float(p[1]), float(p[2])
        except ValueError:
            return None
        return min(1.0, done / target) if target > 0 else None
    return None


def load_image(scene, out):
    name = "ember: %s" % scene.name
    old = bpy.data.images.get(name)
    if old is not None:
        bpy.data.images.remove(old)
    img = bpy.data.images.load(out, check_existing=False)
    img.name = name
    return img


def render_blend(executable, out="", spp=None, seed=None, scene=None):
    """Synchronous: export, render, load. Returns the image. Raises ExportError or RuntimeError."""
    scene = scene or bpy.context.scene
    scene_json, out = write_scene(scene, out, spp, seed)
    proc = start_render(executable, scene_json, out)
    for line in proc.stdout:
        parse_progress(line)
    err = proc.stderr.read()
    if proc.wait() != 0:
        raise RuntimeError("ember failed: " + (err.strip().splitlines() or ["(no message)"])[-1])
    return load_image(scene, out)


class EmberPreferences(bpy.types.AddonPreferences):
    bl_idname = __name__
    executable: bpy.props.StringProperty(name="ember executable", subtype="FILE_PATH",
                                         description="build/ember of an ember checkout (else EMBER, else ember on the PATH)")


class EmberSettings(bpy.types.PropertyGroup):
    output: bpy.props.StringProperty(name="Output", subtype="FILE_PATH", default="//ember.exr",
                                     description="The EXR ember writes (its scene JSON goes next to it)")
    samples: bpy.props.IntProperty(name="Samples", default=0, min=0,
                                   description="Samples per pixel; 0 takes Cycles' render samples")


class EMBER_OT_render(bpy.types.Operator):
    """Export the scene's volume to ember, render it there and load the image"""
    bl_idname = "ember.render"
    bl_label = "Render with ember"

    _timer = None
    _proc = None

    def execute(self, context):
        return self.invoke(context, None)

    def invoke(self, context, event):
        scene = context.scene
        st = scene.ember
        try:
            scene_json, self._out = write_scene(scene, st.output, st.samples or None)
            self._proc = start_render(_prefs_executable(context), scene_json, self._out)
        except export.ExportError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        if bpy.app.background:
            for line in self._proc.stdout:
                parse_progress(line)
            return self._finish(context)
        os.set_blocking(self._proc.stdout.fileno(), False)
        wm = context.window_manager
        wm.progress_begin(0, 100)
        self._timer = wm.event_timer_add(0.25, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self._proc.terminate()
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        try:
            for line in iter(self._proc.stdout.readline, ""):
                f = parse_progress(line)
                if f is not None:
                    context.window_manager.progress_update(int(100 * f))
                    context.workspace.status_text_set("ember: %d%%" % int(100 * f))
        except (BlockingIOError, TypeError):
            pass
        if self._proc.poll() is None:
            return {"PASS_THROUGH"}
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
        return self._finish(context)

    def _finish(self, context):
        err = self._proc.stderr.read() or ""
        if self._proc.wait() != 0 or not os.path.exists(self._out):
            self.report({"ERROR"}, "ember failed: " + (err.strip().splitlines() or ["(no message)"])[-1])
            return {"CANCELLED"}
        img = load_image(context.scene, self._out)
        for area in (context.screen.areas if context.screen else []):
            if area.type == "IMAGE_EDITOR":
                area.spaces.active.image = img
        self.report({"INFO"}, "ember: rendered %s" % self._out)
        return {"FINISHED"}


class EMBER_PT_render(bpy.types.Panel):
    bl_label = "ember"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"

    def draw(self, context):
        col = self.layout.column()
        col.prop(context.scene.ember, "output")
        col.prop(context.scene.ember, "samples")
        col.operator(EMBER_OT_render.bl_idname, icon="RENDER_STILL")


CLASSES = (EmberPreferences, EmberSettings, EMBER_OT_render, EMBER_PT_render)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Scene.ember = bpy.props.PointerProperty(type=EmberSettings)


def unregister():
    del bpy.types.Scene.ember
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
