"""The open .blend as an ember scene (JSON): the active camera, the one volume object with a
Principled Volume, the render settings. No bpy state is changed. Anything the export cannot map
raises ExportError with one line naming the object and the socket or setting.

volume.convention is "blender": ember then samples the VDB's voxels where Cycles does, with Cycles'
blackbody law and the Principled Volume's meaning (ember's docs/design.md, "Conventions").
"""
import math

import bpy
import mathutils


class ExportError(Exception):
    """One line for the user: what cannot be exported, and where."""


# Principled Volume inputs -> ember's volume.principled_volume keys.
COLOUR_SOCKETS = {"Color": "color", "Absorption Color": "absorption_color", "Emission Color": "emission_color",
                  "Blackbody Tint": "blackbody_tint"}
VALUE_SOCKETS = {"Density": "density", "Anisotropy": "anisotropy", "Emission Strength": "emission_strength",
                 "Blackbody Intensity": "blackbody_intensity", "Temperature": "temperature"}
STRING_SOCKETS = {"Density Attribute": "density_attribute", "Color Attribute": "color_attribute",
                  "Temperature Attribute": "temperature_attribute"}


def _where(obj, mat, socket):
    return "object \"%s\", material \"%s\", socket \"%s\"" % (obj.name, mat.name, socket)


def _volume_shader(obj):
    """The Principled Volume node that feeds the object's material output, and its material."""
    mats = [s.material for s in obj.material_slots if s.material] or list(getattr(obj.data, "materials", []))
    mats = [m for m in mats if m]
    if not mats:
        raise ExportError("object \"%s\": no material (ember needs a Principled Volume)" % obj.name)
    mat = mats[0]
    if not mat.use_nodes or not mat.node_tree:
        raise ExportError("object \"%s\", material \"%s\": not a node material" % (obj.name, mat.name))
    outs = [n for n in mat.node_tree.nodes if n.type == "OUTPUT_MATERIAL" and n.target in ("ALL", "CYCLES")]
    active = [n for n in outs if n.is_active_output] or outs
    if not active:
        raise ExportError("object \"%s\", material \"%s\": no Material Output node" % (obj.name, mat.name))
    sock = active[0].inputs["Volume"]
    if not sock.is_linked:
        raise ExportError(_where(obj, mat, "Volume") + " of the Material Output is not connected")
    node = sock.links[0].from_node
    if node.type != "PRINCIPLED_VOLUME":
        raise ExportError(_where(obj, mat, "Volume") + " of the Material Output is driven by a \"%s\" node; the ember "
                          "add-on maps a Principled Volume only" % node.bl_label)
    surf = active[0].inputs["Surface"]
    if surf.is_linked:
        raise ExportError(_where(obj, mat, "Surface") + " is connected; ember renders the volume only")
    return node, mat


def _attribute_of(obj, mat, sock):
    """(attribute name, factor) for a socket driven by an Attribute node, optionally through a Math
    Multiply by a constant; ExportError for anything else."""
    node = sock.links[0].from_node
    factor = 1.0
    if node.type == "MATH" and node.operation == "MULTIPLY":
        a, b = node.inputs[0], node.inputs[1]
        if a.is_linked and not b.is_linked:
            factor, node = b.default_value, a.links[0].from_node
        elif b.is_linked and not a.is_linked:
            factor, node = a.default_value, b.links[0].from_node
        else:
            node = None
    if node is not None and node.type == "ATTRIBUTE" and node.attribute_type == "GEOMETRY" and node.attribute_name:
        return node.attribute_name, factor
    raise ExportError(_where(obj, mat, sock.name) + " is driven by a \"%s\" node, which the ember add-on cannot map "
                      "(it maps values, and an Attribute node feeding Emission Strength)"
                      % sock.links[0].from_node.bl_label)


def principled_volume(obj):
    node, mat = _volume_shader(obj)
    pv = {}
    for name, key in COLOUR_SOCKETS.items():
        s = node.inputs[name]
        if s.is_linked:
            raise ExportError(_where(obj, mat, name) + " is driven by a \"%s\" node, which the ember add-on cannot map"
                              % s.links[0].from_node.bl_label)
        pv[key] = [float(c) for c in s.default_value[:3]]
    for name, key in VALUE_SOCKETS.items():
        s = node.inputs[name]
        if s.is_linked:
            if name != "Emission Strength":
                raise ExportError(_where(obj, mat, name) + " is driven by a \"%s\" node, which the ember add-on cannot "
                                  "map" % s.links[0].from_node.bl_label)
            attr, factor = _attribute_of(obj, mat, s)
            pv["emission_strength_attribute"] = attr
            pv[key] = float(factor)
        else:
            pv[key] = float(s.default_value)
    for name, key in STRING_SOCKETS.items():
        s = node.inputs[name]
        if s.is_linked:
            raise ExportError(_where(obj, mat, name) + " is connected; the ember add-on maps its text only")
        pv[key] = s.default_value
    if "Weight" in node.inputs and node.inputs["Weight"].is_linked:
        raise ExportError(_where(obj, mat, "Weight") + " is connected; the ember add-on cannot map it")
    if pv["color_attribute"]:
        grids = obj.data.grids
        if grids.get(pv["color_attribute"]) is not None:
            raise ExportError(_where(obj, mat, "Color Attribute") + " names grid \"%s\": a per-voxel colour is not "
                              "supported by ember" % pv["color_attribute"])
        del pv["color_attribute"]  # Cycles ignores an attribute the file does not have
    else:
        del pv["color_attribute"]
    return pv


def _transform(obj):
    loc, rot, scale = obj.matrix_world.decompose()
    rebuilt = mathutils.Matrix.LocRotScale(loc, rot, scale)
    if any(abs(a - b) > 1e-5 * max(1.0, abs(b)) for ra, rb in zip(rebuilt, obj.matrix_world) for a, b in zip(ra, rb)):
        raise ExportError("object \"%s\": its transform has a shear, which ember's volume.transform cannot hold" % obj.name)
    e = rot.to_euler("XYZ")  # ember: rotate x, then y, then z
    return {"scale": list(scale), "rotate_deg": [math.degrees(a) for a in e], "translate": list(loc)}


def _camera(scene, width, height):
    cam_obj = scene.camera
    if cam_obj is None:
        raise ExportError("scene \"%s\": no active camera" % scene.name)
    cam = cam_obj.data
    if cam.shift_x != 0.0 or cam.shift_y != 0.0:
        raise ExportError("camera \"%s\": lens shift is not supported by ember" % cam_obj.name)
    m = cam_obj.matrix_world
    pos = m.translation
    forward = -(m.to_3x3() @ mathutils.Vector((0, 0, 1))).normalized()
    up = (m.to_3x3() @ mathutils.Vector((0, 1, 0))).normalized()
    out = {"position": list(pos), "look_at": list(pos + forward), "up": list(up)}
    aspect = (width * scene.render.pixel_aspect_x) / (height * scene.render.pixel_aspect_y)
    fit = cam.sensor_fit
    horizontal = fit == "HORIZONTAL" or (fit == "AUTO" and aspect >= 1.0)
    if cam.type == "ORTHO":
        # ortho_scale spans the fitted axis.
        out["projection"] = "orthographic"
        out["ortho_height"] = cam.ortho_scale / aspect if horizontal else cam.ortho_scale
    elif cam.type == "PERSP":
        sensor = cam.sensor_height if fit == "VERTICAL" else cam.sensor_width
        half = 0.5 * sensor / cam.lens
        half_h = half / aspect if horizontal else half
        out["fov_deg"] = math.degrees(2.0 * math.atan(half_h))
    else:
        raise ExportError("camera \"%s\": a %s camera is not supported by ember" % (cam_obj.name, cam.type.lower()))
    return out


def _environment(scene):
    w = scene.world
    if w is None:
        return None
    if not w.use_nodes:
        c = list(w.color)
    else:
        outs = [n for n in w.node_tree.nodes if n.type == "OUTPUT_WORLD" and n.is_active_output]
        if not outs or not outs[0].inputs["Surface"].is_linked:
            return None
        bg = outs[0].inputs["Surface"].links[0].from_node
        if bg.type != "BACKGROUND":
            raise ExportError("world \"%s\": its output is driven by a \"%s\" node; the ember add-on maps a plain "
                              "Background" % (w.name, bg.bl_label))
        for s in ("Color", "Strength"):
            if bg.inputs[s].is_linked:
                raise ExportError("world \"%s\", socket \"%s\" is connected (a texture?): the ember add-on maps a "
                                  "constant background only" % (w.name, s))
        c = [float(x) * bg.inputs["Strength"].default_value for x in bg.inputs["Color"].default_value[:3]]
    return None if max(c) <= 0.0 else {"radiance": c}


def volume_objects(scene, depsgraph=None):
    return [o for o in scene.objects if o.type == "VOLUME" and o.visible_get() and not o.hide_render]


def scene_dict(scene, spp=None, seed=None):
    """The ember scene for `scene` (a bpy Scene) at its current frame."""
    width = int(scene.render.resolution_x * scene.render.resolution_percentage / 100)
    height = int(scene.render.resolution_y * scene.render.resolution_percentage / 100)
    vols = volume_objects(scene)
    if not vols:
        raise ExportError("scene \"%s\": no visible volume object" % scene.name)
    if len(vols) > 1:
        raise ExportError("scene \"%s\": %d volume objects (%s); ember renders one volume a scene" % (
            scene.name, len(vols), ", ".join("\"%s\"" % o.name for o in vols)))
    obj = vols[0]
    vol = obj.data
    path = bpy.path.abspath(vol.grids.frame_filepath or vol.filepath)
    if not path:
        raise ExportError("object \"%s\": its volume has no file" % obj.name)
    cy = getattr(scene, "cycles", None)
    samples = spp or (cy.samples if cy else 64)
    depth = min(cy.volume_bounces, cy.max_bounces) if cy else 16
    s = {
        "camera": _camera(scene, width, height),
        "film": {"width": width, "height": height},
        "volume": {"file": path, "convention": "blender", "principled_volume": principled_volume(obj),
                   "transform": _transform(obj)},
        "integrator": {"spp": int(samples), "seed": int(seed if seed is not None else (cy.seed if cy else 1)),
                       "max_depth": max(1, int(depth))},
    }
    pv = s["volume"]["principled_volume"]
    env = _environment(scene)
    if env:
        s["environment"] = env
    if max(pv["color"]) > 0.0 and depth == 0:
        # Cycles' Volume Bounces 0: no path goes on past a scattering event, so (with no lamp, and
        # ember has none) scattered light never reaches the camera; out-scattering still dims. With a
        # black Absorption Color and Color <= 1, extinction is Density whatever the Color: Color 0
        # renders the same picture.
        if env or max(pv["absorption_color"]) > 0.0 or max(pv["color"]) > 1.0:
            raise ExportError("scene \"%s\": Volume Bounces is 0 with a scattering material; ember scatters at "
                              "least once: set Light Paths > Max Bounces > Volume to 1 or more" % scene.name)
        pv["color"] = [0.0, 0.0, 0.0]
    elif max(pv["color"]) > 0.0:
        s["integrator"]["technique"] = "fnee"
    if scene.render.use_motion_blur:
        raise ExportError("scene \"%s\": motion blur is on; the ember add-on does not export it yet" % scene.name)
    return s
