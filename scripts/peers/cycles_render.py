# Renders an ember scene (JSON) with Blender's Cycles, headless, as ember's third peer.
#
#   blender -b --factory-startup -t THREADS -P scripts/peers/cycles_render.py -- SCENE.json OUT.exr
#           [--spp N] [--seed S] [--width W --height H] [--threads T] [--step-rate R]
#
# It builds Cycles' scene from the JSON: the camera, a volume object on volume.file with a
# Principled Volume (volume.principled_volume, or the ember keys that mean the same under
# volume.convention "blender": sigma_t_scale = Density, albedo = Color with a black Absorption
# Color, phase_g = Anisotropy, a temperature grid = Blackbody Intensity 1 with Temperature =
# temperature_scale), a constant environment as the world colour, and the integrator's depth as
# Cycles' bounces. Film: box filter one pixel wide, no denoising, no adaptive sampling, no
# clamping, Standard view, OpenEXR float. A scene of convention "openvdb" (voxel i at i x voxel
# size) is moved by half a voxel, since Cycles 3.4 samples voxel i at (i + 0.5) x voxel size.
# It prints one JSON line last: {"seconds": render seconds, "spp": ..., "blender": version}.
# A scene Cycles cannot be made to render the same (a feature this script does not translate)
# is refused on one line naming the key.
import json
import math
import os
import sys
import time

import bpy
import mathutils


def fail(msg):
    print("cycles_render: " + msg, file=sys.stderr)
    sys.exit(2)


def vec3(v, default):
    if v is None:
        return list(default)
    if isinstance(v, (int, float)):
        return [float(v)] * 3
    return [float(x) for x in v]


def parse_args(argv):
    if len(argv) < 2:
        fail("usage: blender -b -P cycles_render.py -- SCENE.json OUT.exr [--spp N] [--seed S] [--width W] "
             "[--height H] [--threads T] [--step-rate R]")
    a = {"scene": argv[0], "out": argv[1], "spp": None, "seed": None, "width": None, "height": None,
         "threads": 2, "step_rate": 1.0}
    i = 2
    while i < len(argv):
        k = argv[i].lstrip("-").replace("-", "_")
        if k not in a or i + 1 >= len(argv):
            fail("unknown or incomplete option " + argv[i])
        a[k] = float(argv[i + 1]) if k == "step_rate" else int(argv[i + 1])
        i += 2
    return a


def material_of(vol, scene_path):
    """The Principled Volume's socket values for the scene's volume (Cycles' meaning)."""
    conv = vol.get("convention", (vol.get("emission") or {}).get("convention", "openvdb"))
    if conv == "ember":
        conv = "openvdb"
    pv = dict(color=[0.5] * 3, density=1.0, density_attribute="density", anisotropy=0.0,
              absorption_color=[0.0] * 3, emission_strength=0.0, emission_color=[1.0] * 3,
              blackbody_intensity=0.0, blackbody_tint=[1.0] * 3, temperature=1000.0,
              temperature_attribute="temperature", emission_strength_attribute="")
    if "principled_volume" in vol:
        for k, v in vol["principled_volume"].items():
            if k not in pv and k != "color_attribute":
                fail("%s: volume.principled_volume.%s is not a Principled Volume key" % (scene_path, k))
            pv[k] = vol["principled_volume"][k]
        for k in ("color", "absorption_color", "emission_color", "blackbody_tint"):
            pv[k] = vec3(pv[k], [0, 0, 0])
        return conv, pv
    # ember's keys, which mean the same as these sockets (absorption colour black).
    pv["density"] = float(vol.get("sigma_t_scale", 1.0))
    pv["density_attribute"] = vol.get("density_grid", "density")
    pv["color"] = vec3(vol.get("albedo"), [0, 0, 0])
    pv["anisotropy"] = float(vol.get("phase_g", 0.0))
    em = vol.get("emission")
    if em is not None:
        if em.get("weighting", "none") != "none":
            fail("%s: volume.emission.weighting %s: Cycles does not weight emission by density" % (scene_path, em["weighting"]))
        if "grid" in em:
            pv["emission_strength"] = float(em.get("scale", 1.0))
            pv["emission_strength_attribute"] = em["grid"]
            pv["emission_color"] = vec3(em.get("color"), [1, 1, 1])
        else:
            if conv != "blender":
                fail("%s: a blackbody under convention %s (ember's law) has no Cycles equivalent; use "
                     "volume.convention \"blender\"" % (scene_path, conv))
            for k in ("temperature_offset", "temperature_cutoff"):
                if float(em.get(k, 0.0)) != 0.0:
                    fail("%s: volume.emission.%s has no Principled Volume socket" % (scene_path, k))
            pv["blackbody_intensity"] = 1.0
            pv["temperature"] = float(em.get("temperature_scale", 1000.0))
            pv["temperature_attribute"] = em.get("temperature_grid", "temperature")
            pv["blackbody_tint"] = [float(em.get("scale", 1.0))] * 3
    return conv, pv


def look_at_matrix(pos, target, up):
    p = mathutils.Vector(pos)
    f = (mathutils.Vector(target) - p).normalized()
    r = f.cross(mathutils.Vector(up)).normalized()
    u = r.cross(f)
    m = mathutils.Matrix.Identity(4)
    for i in range(3):
        m[i][0], m[i][1], m[i][2], m[i][3] = r[i], u[i], -f[i], p[i]
    return m


def transform_matrix(t):
    """volume.transform (one key): scale, then rotate x, y, z, then translate."""
    s = vec3(t.get("scale"), [1, 1, 1])
    rx, ry, rz = (math.radians(x) for x in vec3(t.get("rotate_deg"), [0, 0, 0]))
    tr = vec3(t.get("translate"), [0, 0, 0])
    S = mathutils.Matrix.Diagonal((s[0], s[1], s[2], 1.0))
    R = (mathutils.Matrix.Rotation(rz, 4, "Z") @ mathutils.Matrix.Rotation(ry, 4, "Y") @
         mathutils.Matrix.Rotation(rx, 4, "X"))
    return mathutils.Matrix.Translation(tr) @ R @ S


def build(scene_json, a):
    sc = bpy.context.scene
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    sc.render.engine = "CYCLES"
    cy = sc.cycles
    cy.device = "CPU"
    integ = scene_json.get("integrator", {})
    cy.samples = a["spp"] or int(integ.get("spp", 64))
    cy.seed = a["seed"] if a["seed"] is not None else int(integ.get("seed", 1))
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = 0.0
    depth = int(integ.get("max_depth", 16))
    if depth < 0:
        depth = 1024
    cy.max_bounces = depth
    cy.volume_bounces = depth
    cy.diffuse_bounces = cy.glossy_bounces = cy.transmission_bounces = 0
    cy.transparent_max_bounces = 256
    cy.volume_step_rate = a["step_rate"]
    cy.volume_max_steps = 100000
    cy.pixel_filter_type = "BOX"
    cy.filter_width = 1.0
    sc.render.threads_mode = "FIXED"
    sc.render.threads = a["threads"]
    sc.view_settings.view_transform = "Standard"
    sc.view_settings.look = "None"
    sc.view_settings.exposure = 0.0
    sc.view_settings.gamma = 1.0
    film = scene_json.get("film", {})
    sc.render.resolution_x = a["width"] or int(film.get("width", 256))
    sc.render.resolution_y = a["height"] or int(film.get("height", 256))
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "OPEN_EXR"
    sc.render.image_settings.color_depth = "32"
    sc.render.image_settings.exr_codec = "ZIP"

    # World: black, or the constant environment.
    sc.world = bpy.data.worlds.new("ember-world")
    sc.world.use_nodes = True
    bg = sc.world.node_tree.nodes["Background"]
    env = scene_json.get("environment")
    if env is not None and "file" in env:
        fail("%s: environment.file: this script translates a constant environment only" % a["scene"])
    rad = vec3((env or {}).get("radiance"), [0, 0, 0])
    bg.inputs["Color"].default_value = (rad[0], rad[1], rad[2], 1.0)
    bg.inputs["Strength"].default_value = 1.0

    cam_json = scene_json.get("camera", {})
    if "shutter" in cam_json and cam_json["shutter"][0] != cam_json["shutter"][1]:
        fail("%s: camera.shutter: motion blur is not translated" % a["scene"])
    cam = bpy.data.cameras.new("ember-camera")
    cam.sensor_fit = "VERTICAL"
    if cam_json.get("projection", "perspective") == "orthographic":
        cam.type = "ORTHO"
        aspect = sc.render.resolution_x / sc.render.resolution_y
        cam.ortho_scale = float(cam_json.get("ortho_height", 2.0)) * max(1.0, aspect)
    else:
        cam.angle_y = math.radians(float(cam_json.get("fov_deg", 35.0)))
    cam.clip_start = 1e-4
    cam.clip_end = 1e6
    co = bpy.data.objects.new("ember-camera", cam)
    sc.collection.objects.link(co)
    co.matrix_world = look_at_matrix(vec3(cam_json.get("position"), [0, 0, 5]), vec3(cam_json.get("look_at"), [0, 0, 0]),
                                     vec3(cam_json.get("up"), [0, 1, 0]))
    sc.camera = co

    vol_json = scene_json["volume"]
    if vol_json.get("motion") or isinstance(vol_json.get("transform"), list):
        fail("%s: volume.motion / keyed volume.transform: motion blur is not translated" % a["scene"])
    path = vol_json["file"]
    if not os.path.isabs(path):
        path = os.path.join(os.path.dirname(os.path.abspath(a["scene"])), path)
    vol = bpy.data.volumes.new("ember-volume")
    vol.filepath = path
    vol.render.precision = "FULL"
    vol.render.space = "OBJECT"
    vol.render.step_size = 0.0
    if not vol.grids.load():
        fail("%s: volume.file %s: Blender cannot read it (%s)" % (a["scene"], path, vol.grids.error_message))
    vo = bpy.data.objects.new("ember-volume", vol)
    sc.collection.objects.link(vo)
    conv, pv = material_of(vol_json, a["scene"])
    m = mathutils.Matrix.Identity(4)
    if "transform" in vol_json:
        m = transform_matrix(vol_json["transform"])
    if conv != "blender":
        # ember samples voxel i at i; Cycles at i + 0.5: move the object back by half a voxel.
        g = vol.grids.get(pv["density_attribute"])
        if g is None:
            fail("%s: no grid %s in %s" % (a["scene"], pv["density_attribute"], path))
        idx = g.matrix_object
        shift = idx.to_3x3() @ mathutils.Vector((-0.5, -0.5, -0.5))
        m = m @ mathutils.Matrix.Translation(shift)
    vo.matrix_world = m

    mat = bpy.data.materials.new("ember-material")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    p = nt.nodes.new("ShaderNodeVolumePrincipled")
    nt.links.new(p.outputs["Volume"], out.inputs["Volume"])
    p.inputs["Color"].default_value = (*pv["color"], 1.0)
    p.inputs["Density"].default_value = float(pv["density"])
    p.inputs["Density Attribute"].default_value = pv["density_attribute"]
    p.inputs["Anisotropy"].default_value = float(pv["anisotropy"])
    p.inputs["Absorption Color"].default_value = (*pv["absorption_color"], 1.0)
    p.inputs["Emission Color"].default_value = (*pv["emission_color"], 1.0)
    p.inputs["Blackbody Intensity"].default_value = float(pv["blackbody_intensity"])
    p.inputs["Blackbody Tint"].default_value = (*pv["blackbody_tint"], 1.0)
    p.inputs["Temperature"].default_value = float(pv["temperature"])
    p.inputs["Temperature Attribute"].default_value = pv["temperature_attribute"]
    p.inputs["Emission Strength"].default_value = float(pv["emission_strength"])
    if pv["emission_strength_attribute"]:
        # An Attribute node drives Emission Strength: strength x attribute.
        at = nt.nodes.new("ShaderNodeAttribute")
        at.attribute_name = pv["emission_strength_attribute"]
        mul = nt.nodes.new("ShaderNodeMath")
        mul.operation = "MULTIPLY"
        mul.inputs[1].default_value = float(pv["emission_strength"])
        nt.links.new(at.outputs["Fac"], mul.inputs[0])
        nt.links.new(mul.outputs[0], p.inputs["Emission Strength"])
    vol.materials.append(mat)
    sc.render.filepath = a["out"]


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    a = parse_args(argv)
    with open(a["scene"]) as f:
        scene_json = json.load(f)
    build(scene_json, a)
    t0 = time.time()
    bpy.ops.render.render(write_still=True)
    seconds = time.time() - t0
    if not os.path.exists(a["out"]):
        fail("Cycles wrote no image to " + a["out"])
    print(json.dumps({"seconds": seconds, "spp": bpy.context.scene.cycles.samples, "blender": bpy.app.version_string}))


main()
