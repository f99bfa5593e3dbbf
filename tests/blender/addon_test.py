# The Blender add-on (integrations/blender) run by the real Blender, headless:
#
#   blender -b --factory-startup -t 2 --python tests/blender/addon_test.py -- --ember BUILD/ember \
#           --vdb EXPLOSION.vdb --out DIR [--size 64] [--spp 64]
#
# 1. Builds a .blend as a user would: a volume object on EXPLOSION.vdb (mkvol explosion --as blender)
#    with a Principled Volume (Color black, Density 1.5, Blackbody Intensity 1), a camera, Cycles'
#    film settings; saves it and opens it again.
# 2. Exports and renders it with the add-on (ember), and renders the same .blend with Cycles.
# 3. Checks issue 28's targets between the two: luminance mean within 2%, channel means within 3%,
#    16x16 block means within 3% RMS (blocks above a tenth of the mean).
# 4. Bad input: a Noise Texture driving the Principled Volume's Color is refused on one line naming
#    the object and the socket, and nothing is written.
# Exit status 0 when all hold; 1 with the failures printed.
import math
import os
import sys

import bpy
import numpy as np

argv = sys.argv[sys.argv.index("--") + 1:]
args = dict(zip(argv[0::2], argv[1::2]))
EMBER, VDB, OUT = os.path.abspath(args["--ember"]), os.path.abspath(args["--vdb"]), os.path.abspath(args["--out"])
SIZE, SPP = int(args.get("--size", 64)), int(args.get("--spp", 64))
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "integrations", "blender"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts", "peers"))
os.makedirs(OUT, exist_ok=True)
failures = []
passes = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    (passes if ok else failures).append(what)


def build_blend(path, noise_colour=False):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.samples = SPP
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.use_denoising = False
    sc.cycles.pixel_filter_type = "BOX"
    sc.cycles.filter_width = 1.0
    sc.cycles.volume_bounces = 16
    sc.view_settings.view_transform = "Standard"
    sc.render.resolution_x = sc.render.resolution_y = SIZE
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "OPEN_EXR"
    sc.render.image_settings.color_depth = "32"
    sc.world = bpy.data.worlds.new("World")
    sc.world.use_nodes = True
    sc.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    sc.collection.objects.link(cam)
    cam.data.sensor_fit = "VERTICAL"
    cam.data.angle_y = math.radians(35.0)
    cam.location = (0.0, 0.3, 3.3)
    cam.rotation_euler = (math.atan2(-0.3, 3.3), 0.0, 0.0)  # -z turned down: looks at the origin
    sc.camera = cam
    vol = bpy.data.volumes.new("Fire")
    vol.filepath = VDB
    vol.render.precision = "FULL"
    obj = bpy.data.objects.new("Fire", vol)
    sc.collection.objects.link(obj)
    mat = bpy.data.materials.new("FireMaterial")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    pv = nt.nodes.new("ShaderNodeVolumePrincipled")
    nt.links.new(pv.outputs["Volume"], out.inputs["Volume"])
    pv.inputs["Color"].default_value = (0, 0, 0, 1)
    pv.inputs["Density"].default_value = 1.5
    pv.inputs["Blackbody Intensity"].default_value = 1.0
    if noise_colour:
        noise = nt.nodes.new("ShaderNodeTexNoise")
        nt.links.new(noise.outputs["Color"], pv.inputs["Color"])
    vol.materials.append(mat)
    bpy.ops.wm.save_as_mainfile(filepath=path)


def pixels(path):
    img = bpy.data.images.load(path, check_existing=False)
    a = np.array(img.pixels[:], dtype=np.float64).reshape(img.size[1], img.size[0], img.channels)[..., :3]
    bpy.data.images.remove(img)
    return a


import ember_render  # noqa: E402  (the add-on, from integrations/blender)
from agreement import agreement  # noqa: E402  (issue 28's measures, scripts/peers/agreement.py)


def open_fresh(blend, exr):
    """Opens `blend` with the add-on registered; removes what an earlier run left at `exr`."""
    bpy.ops.wm.open_mainfile(filepath=blend)
    ember_render.register()
    for p in (exr, exr + ".scene.json"):
        if os.path.exists(p):
            os.remove(p)

# 1-3: export, render, compare with Cycles.
blend = os.path.join(OUT, "fire.blend")
build_blend(blend)
ember_exr = os.path.join(OUT, "fire-ember.exr")
open_fresh(blend, ember_exr)
img = ember_render.render_blend(EMBER, out=ember_exr)
check(img.name == "ember: %s" % bpy.context.scene.name and os.path.exists(ember_exr), "the add-on rendered and loaded %s" % ember_exr)
scene_json = open(ember_exr + ".scene.json").read()
check('"convention": "blender"' in scene_json and '"principled_volume"' in scene_json, "the export wrote a blender-convention scene")
cycles_exr = os.path.join(OUT, "fire-cycles.exr")
bpy.context.scene.render.filepath = cycles_exr
bpy.ops.render.render(write_still=True)
r = agreement(pixels(ember_exr), pixels(cycles_exr))
lum, chan, brms = r["lum_ratio"], r["channel_ratio"], r["block_rms"]
print("ember / Cycles: luminance %.4f, channels %s, 16x16 block RMS %.4f" % (lum, np.round(chan, 4), brms))
check(abs(lum - 1) <= 0.02, "luminance mean within 2%% of Cycles' (%.4f)" % lum)
check(all(abs(c - 1) <= 0.03 for c in chan), "channel means within 3%% of Cycles' (%s)" % np.round(chan, 4))
check(brms <= 0.03, "16x16 block means within 3%% RMS of Cycles' (%.4f)" % brms)
ember_render.unregister()

# 4: what the add-on cannot map is refused on one line, and nothing is written.
bad = os.path.join(OUT, "noise.blend")
build_blend(bad, noise_colour=True)
bad_exr = os.path.join(OUT, "noise-ember.exr")
open_fresh(bad, bad_exr)
try:
    ember_render.render_blend(EMBER, out=bad_exr)
    check(False, "a Noise Texture on Color is refused")
except ember_render.export.ExportError as e:
    msg = str(e)
    check("\n" not in msg and '"Fire"' in msg and '"Color"' in msg and "Noise Texture" in msg,
          "refused on one line naming the object and the socket: %s" % msg)
check(not os.path.exists(bad_exr) and not os.path.exists(bad_exr + ".scene.json"), "nothing written for the refused scene")
ember_render.unregister()

print("%d passed, %d failed" % (len(passes), len(failures)))
sys.exit(1 if failures else 0)
