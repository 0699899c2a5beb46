# Run by scripts/blender_check.sh inside Blender:
#   blender -b --factory-startup --python-exit-code 1 --python blender_check.py -- FILE
# Prints "check: ..." lines and raises (exit code 1) on the first failure.
import json
import struct
import sys

import numpy

# Blender 3.4's glTF importer still calls numpy.bool, which numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402  (after the numpy fix)


def say(text):
    print("check: " + text, flush=True)


def require(condition, text):
    if not condition:
        say("FAIL " + text)
        raise SystemExit(1)


def gltf_json(path):
    data = open(path, "rb").read()
    if data[:4] == b"glTF":
        length, kind = struct.unpack_from("<I4s", data, 12)
        require(kind == b"JSON", "first GLB chunk is JSON")
        return json.loads(data[20:20 + length])
    return json.loads(data)


path = sys.argv[sys.argv.index("--") + 1]
document = gltf_json(path)
names = document["meshes"][0]["extras"]["targetNames"]
say("%s: %d morph targets %s .. %s" % (path, len(names), names[0], names[-1]))

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
say("Blender %s imported it" % bpy.app.version_string)

objects = [o for o in bpy.context.scene.objects if o.type == "MESH"]
require(len(objects) == 1, "one mesh object (found %d)" % len(objects))
obj = objects[0]
mesh = obj.data
say("object %r: %d vertices, %d faces, %d UV layers, %d materials" %
    (obj.name, len(mesh.vertices), len(mesh.polygons), len(mesh.uv_layers), len(mesh.materials)))

primitive = document["meshes"][0]["primitives"][0]
uv_sets = sum(1 for name in primitive["attributes"] if name.startswith("TEXCOORD_"))
require(len(mesh.uv_layers) == uv_sets, "one UV layer per TEXCOORD_n (%d)" % uv_sets)
if "material" in primitive:
    source = document["materials"][primitive["material"]]
    require(len(mesh.materials) == 1 and mesh.materials[0].name == source.get("name", mesh.materials[0].name),
            "the material %r" % source.get("name"))
    images = [n.image for n in mesh.materials[0].node_tree.nodes if n.type == "TEX_IMAGE" and n.image]
    say("material %r with %d image texture(s) %s" %
        (mesh.materials[0].name, len(images), [(i.name, tuple(i.size)) for i in images]))
    require(len(images) == len(document.get("images", [])), "every image became a texture")
if "COLOR_0" in primitive["attributes"]:
    layers = getattr(mesh, "color_attributes", None) or mesh.vertex_colors
    require(len(layers) >= 1, "COLOR_0 became a color attribute")
    say("color attributes: %s" % [layer.name for layer in layers])

keys = mesh.shape_keys
require(keys is not None, "the mesh has shape keys")
blocks = list(keys.key_blocks)
say("shape keys: %d after the basis %r" % (len(blocks) - 1, blocks[0].name))
require([b.name for b in blocks[1:]] == names,
        "one shape key per morph target, named as targetNames")

animation = keys.animation_data
require(animation is not None and animation.action is not None, "the shape keys are animated")
action = animation.action
curves = {c.data_path: c for c in action.fcurves}
say("action %r: %d fcurves, frames %g to %g" %
    (action.name, len(curves), action.frame_range[0], action.frame_range[1]))

scene = bpy.context.scene
peaks = []
for k, block in enumerate(blocks[1:]):
    curve = curves.get('key_blocks["%s"].value' % block.name)
    require(curve is not None, "an fcurve drives %s" % block.name)
    frame, value = max(((p.co[0], p.co[1]) for p in curve.keyframe_points), key=lambda fv: fv[1])
    require(abs(value - 1) < 1e-6, "%s reaches weight 1 (max %g)" % (block.name, value))
    # Play the scene to that frame and read every key's evaluated value.
    whole = int(numpy.floor(frame))
    scene.frame_set(whole, subframe=frame - whole)
    values = [b.value for b in blocks[1:]]
    others = max([abs(v) for j, v in enumerate(values) if j != k] or [0])
    require(abs(values[k] - 1) < 1e-4 and others < 1e-4,
            "at frame %g only %s is on (it is %g, the largest other %g)" %
            (frame, block.name, values[k], others))
    peaks.append(frame)
require(all(a < b for a, b in zip(peaks, peaks[1:])), "the keys peak one after another")
say("playing: frame %s shows only its own shape key at weight 1" %
    ", ".join("%g" % p for p in peaks))

# The shape itself moves: the last key's vertices against the basis.
basis = numpy.array([v.co[:] for v in blocks[0].data])
last = numpy.array([v.co[:] for v in blocks[-1].data])
say("the last shape key moves vertices by up to %.4g (basis extent %.4g)" %
    (numpy.abs(last - basis).max(), numpy.ptp(basis, axis=0).max()))
require(numpy.abs(last - basis).max() > 0, "the last shape key differs from the basis")
say("OK %s" % path)
