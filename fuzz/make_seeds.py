#!/usr/bin/env python3
"""Writes the fuzzers' seed corpus (fuzz/corpus/), small valid and nearly
valid inputs of every format. Re-run after changing it; the files are
committed so that a fuzz run starts from them.

mesh/: one byte choosing the format (see mesh_reader_fuzzer.cpp), then the file.
pins/: two bytes of vertex count (little-endian), then the pin list."""
import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
FORMATS = {"obj": 0, "off": 1, "ply": 2, "stl": 3, "gltf": 4, "glb": 5}

# The unit cube, outward quads (vertex v at (bit 0, bit 1, bit 2) of v).
V = [(v & 1, (v >> 1) & 1, (v >> 2) & 1) for v in range(8)]
Q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
T = [t for q in Q for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def obj():
    return "".join("v %g %g %g\n" % p for p in V) + "".join(
        "f %s\n" % " ".join(str(i + 1) for i in q) for q in Q)


def off():
    return "OFF\n%d %d 0\n" % (len(V), len(Q)) + "".join("%g %g %g\n" % p for p in V) + "".join(
        "4 %s\n" % " ".join(map(str, q)) for q in Q)


def ply_header(fmt):
    return ("ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\n"
            "end_header\n" % (fmt, len(V), len(Q)))


def ply_ascii():
    return ply_header("ascii") + "".join("%g %g %g\n" % p for p in V) + "".join(
        "4 %s\n" % " ".join(map(str, q)) for q in Q)


def ply_binary():
    body = b"".join(struct.pack("<3f", *p) for p in V) + b"".join(
        struct.pack("<B4i", 4, *q) for q in Q)
    return ply_header("binary_little_endian").encode() + body


def stl_ascii():
    out = "solid box\n"
    for t in T:
        out += "facet normal 0 0 0\nouter loop\n"
        out += "".join("vertex %g %g %g\n" % V[i] for i in t)
        out += "endloop\nendfacet\n"
    return out + "endsolid box\n"


def stl_binary():
    out = b"seed".ljust(80, b" ") + struct.pack("<I", len(T))
    for t in T:
        out += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *V[i]) for i in t)
        out += struct.pack("<H", 0)
    return out


def gltf_parts():
    positions = b"".join(struct.pack("<3f", *p) for p in V)
    indices = b"".join(struct.pack("<3H", *t) for t in T)
    data = positions + indices
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(data)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(V), "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5123, "count": 3 * len(T), "type": "SCALAR"},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }
    return doc, data


def gltf():
    doc, data = gltf_parts()
    doc["buffers"][0]["uri"] = ("data:application/octet-stream;base64," +
                                base64.b64encode(data).decode())
    return json.dumps(doc)


def glb():
    doc, data = gltf_parts()
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    data += b"\0" * (-len(data) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(data), b"BIN\0") + data
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def write(folder, name, data):
    os.makedirs(os.path.join(HERE, "corpus", folder), exist_ok=True)
    with open(os.path.join(HERE, "corpus", folder, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def main():
    meshes = {"box.obj": obj(), "box.off": off(), "box_ascii.ply": ply_ascii(),
              "box_binary.ply": ply_binary(), "box_ascii.stl": stl_ascii(),
              "box_binary.stl": stl_binary(), "box.gltf": gltf(), "box.glb": glb(),
              "fin.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
              "slashes.obj": obj().replace("f 1 3 4 2", "f 1/1/1 3//2 -5 2/4")}
    for name, data in meshes.items():
        raw = data if isinstance(data, bytes) else data.encode()
        write("mesh", name, bytes([FORMATS[name.rsplit(".", 1)[1]]]) + raw)
    pins = {"list.txt": (8, "# pins\n0, 2\n4-7 # the top\n"),
            "ranges.txt": (100, "0-9,20-29\t50\n99\n"),
            "garbage.txt": (8, "0 2\nfoo\n"),
            "huge.txt": (8, "99999999999999999999-3\n")}
    for name, (count, text) in pins.items():
        write("pins", name, struct.pack("<H", count) + text.encode())


if __name__ == "__main__":
    main()
