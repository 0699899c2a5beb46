#!/usr/bin/env python3
"""Writes the textured keyframes of the golden tests into DIR (default: here).

textured_box.gltf: the unit box as six faces of four vertices each (split at
the hard edges and UV seams, as exporters write it), with NORMAL, TEXCOORD_0,
COLOR_0 (normalized unsigned bytes), a material whose base color is a 2x2
PNG embedded in a buffer view, and a node path root (translation) -> box
(rotation, scale). textured_box_stretched.gltf: the same with the x = 1 side
pulled out to x = 1.5 (a new keyframe; only positions differ).
textured_box_pins.txt: the 12 vertices (file numbering) of the x = 0 corners.

Deterministic: same bytes every run (no dates, sorted keys).
"""
import base64
import json
import math
import os
import struct
import sys
import zlib

SIDES = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
CORNER_UV = [(0, 0), (1, 0), (1, 1), (0, 1)]


def png_2x2():
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    rows = b"\x00\xff\x80\x00\x00\x80\xff" + b"\x00\x20\xc0\x20\xff\xff\xff"
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))


def box(stretch):
    positions, normals, uvs, colors, indices = [], [], [], [], []
    for side, corners in enumerate(SIDES):
        axis = 2 if side < 2 else 1 if side < 4 else 0
        normal = [0.0, 0.0, 0.0]
        normal[axis] = -1.0 if side % 2 == 0 else 1.0
        for c, v in enumerate(corners):
            positions.append(((v & 1) * stretch, float((v >> 1) & 1), float((v >> 2) & 1)))
            normals.append(tuple(normal))
            u, w = CORNER_UV[c]
            uvs.append(((side % 3 + u) / 3.0, (side // 3 + w) / 2.0))
            colors.append((40 * side, 60 * c, 200, 255))
        base = 4 * side
        indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return positions, normals, uvs, colors, indices


def document(stretch):
    positions, normals, uvs, colors, indices = box(stretch)
    data = bytearray()
    views, accessors = [], []

    def view(blob, target=None):
        while len(data) % 4:
            data.append(0)
        entry = {"buffer": 0, "byteOffset": len(data), "byteLength": len(blob)}
        if target:
            entry["target"] = target
        data.extend(blob)
        views.append(entry)
        return len(views) - 1

    def accessor(values, fmt, component_type, kind, target=None, normalized=False, bounds=False):
        blob = b"".join(struct.pack("<" + fmt, *v) for v in values)
        entry = {"bufferView": view(blob, target), "componentType": component_type,
                 "count": len(values), "type": kind}
        if normalized:
            entry["normalized"] = True
        if bounds:
            entry["min"] = [min(v[i] for v in values) for i in range(len(values[0]))]
            entry["max"] = [max(v[i] for v in values) for i in range(len(values[0]))]
        accessors.append(entry)
        return len(accessors) - 1

    attributes = {
        "POSITION": accessor(positions, "3f", 5126, "VEC3", 34962, bounds=True),
        "NORMAL": accessor(normals, "3f", 5126, "VEC3", 34962),
        "TEXCOORD_0": accessor(uvs, "2f", 5126, "VEC2", 34962),
        "COLOR_0": accessor(colors, "4B", 5121, "VEC4", 34962, normalized=True),
    }
    index_accessor = accessor([(i,) for i in indices], "H", 5123, "SCALAR", 34963)
    image_view = view(png_2x2())
    half = math.sqrt(0.5)
    return {
        "asset": {"version": "2.0", "generator": "tests/golden/make_textured_box.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "root", "translation": [1.0, 2.0, 3.0], "children": [1]},
                  {"name": "box", "mesh": 0, "rotation": [0.0, half, 0.0, half],
                   "scale": [2.0, 2.0, 2.0]}],
        "meshes": [{"name": "box", "primitives": [
            {"attributes": attributes, "indices": index_accessor, "material": 0, "mode": 4}]}],
        "materials": [{"name": "painted", "doubleSided": True, "pbrMetallicRoughness": {
            "baseColorFactor": [0.8, 0.7, 0.6, 1.0], "baseColorTexture": {"index": 0},
            "metallicFactor": 0.25, "roughnessFactor": 0.75}}],
        "textures": [{"sampler": 0, "source": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 10497}],
        "images": [{"name": "swatch", "mimeType": "image/png", "bufferView": image_view}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," +
                     base64.b64encode(bytes(data)).decode("ascii")}],
    }


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    for name, stretch in (("textured_box.gltf", 1.0), ("textured_box_stretched.gltf", 1.5)):
        with open(os.path.join(out, name), "w") as f:
            json.dump(document(stretch), f, indent=1, sort_keys=True)
            f.write("\n")
    positions = box(1.0)[0]
    pins = [str(v) for v, p in enumerate(positions) if p[0] == 0]
    with open(os.path.join(out, "textured_box_pins.txt"), "w") as f:
        f.write("# the x = 0 side of textured_box.gltf (every copy of its 4 corners)\n")
        f.write(" ".join(pins) + "\n")


if __name__ == "__main__":
    main()
