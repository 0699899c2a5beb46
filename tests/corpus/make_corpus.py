#!/usr/bin/env python3
"""Writes the bad-input corpus (tests/corpus/files/): small meshes, pin lists
and other inputs, most of them broken in one way, for the cases listed in
cases.tsv and run by tests/cli/corpus.sh. The files are committed; corpus.sh
checks that they are still what this script writes.

    python3 tests/corpus/make_corpus.py [OUTPUT_DIR]"""
import base64
import json
import os
import random
import struct
import sys

# The unit cube (vertex v at (bit 0, bit 1, bit 2) of v), outward quads and
# triangles; "pulled" has its x = 1 side moved out by 0.5.
V = [(v & 1, (v >> 1) & 1, (v >> 2) & 1) for v in range(8)]
PULLED = [(x * 1.5, y, z) for x, y, z in V]
Q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
T = [t for q in Q for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def num(x):
    return "%g" % x  # nan and inf as C's printf writes them


def obj(verts=V, faces=Q):
    return "".join("v %s %s %s\n" % tuple(num(c) for c in p) for p in verts) + "".join(
        "f %s\n" % " ".join(str(i + 1) for i in f) for f in faces)


def off(verts=V, faces=Q):
    return "OFF\n%d %d 0\n" % (len(verts), len(faces)) + "".join(
        "%s %s %s\n" % tuple(num(c) for c in p) for p in verts) + "".join(
        "%d %s\n" % (len(f), " ".join(map(str, f))) for f in faces)


def ply_header(fmt, nv, nf):
    return ("ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\n"
            "end_header\n" % (fmt, nv, nf))


def ply_ascii(verts=V, faces=Q):
    return ply_header("ascii", len(verts), len(faces)) + "".join(
        "%s %s %s\n" % tuple(num(c) for c in p) for p in verts) + "".join(
        "%d %s\n" % (len(f), " ".join(map(str, f))) for f in faces)


def ply_binary(verts=V, faces=Q):
    body = b"".join(struct.pack("<3f", *p) for p in verts) + b"".join(
        struct.pack("<B%di" % len(f), len(f), *f) for f in faces)
    return ply_header("binary_little_endian", len(verts), len(faces)).encode() + body


def stl_ascii(verts=V, tris=T):
    out = "solid box\n"
    for t in tris:
        out += "facet normal 0 0 0\n outer loop\n"
        out += "".join("  vertex %s %s %s\n" % tuple(num(c) for c in verts[i]) for i in t)
        out += " endloop\nendfacet\n"
    return out + "endsolid box\n"


def stl_binary(verts=V, tris=T):
    out = b"binary box".ljust(80, b" ") + struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *verts[i]) for i in t)
        out += struct.pack("<H", 0)
    return out


def gltf_parts(verts=V, tris=T):
    positions = b"".join(struct.pack("<3f", *p) for p in verts)
    indices = b"".join(struct.pack("<3H", *t) for t in tris)
    data = positions + indices
    finite = [p for p in verts if all(c == c and abs(c) != float("inf") for c in p)] or [(0, 0, 0)]
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(data)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(positions), "target": 34962},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices),
             "target": 34963},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(verts), "type": "VEC3",
             "min": [min(p[a] for p in finite) for a in range(3)],
             "max": [max(p[a] for p in finite) for a in range(3)]},
            {"bufferView": 1, "componentType": 5123, "count": 3 * len(tris), "type": "SCALAR"},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }
    return doc, data


def gltf(verts=V, tris=T):
    doc, data = gltf_parts(verts, tris)
    doc["buffers"][0]["uri"] = ("data:application/octet-stream;base64," +
                                base64.b64encode(data).decode())
    return json.dumps(doc, indent=1) + "\n"


def glb(verts=V, tris=T):
    doc, data = gltf_parts(verts, tris)
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    data += b"\0" * (-len(data) % 4)
    chunks = (struct.pack("<I4s", len(text), b"JSON") + text +
              struct.pack("<I4s", len(data), b"BIN\0") + data)
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def with_vertex(verts, index, point):
    verts = list(verts)
    verts[index] = point
    return verts


NAN = float("nan")
INF = float("inf")
RANDOM = random.Random(4)
GARBAGE = bytes(RANDOM.randrange(256) for _ in range(600))

FILES = {
    # Good inputs the cases are built around.
    "box.obj": obj(),
    "box_pulled.obj": obj(PULLED),
    "box.off": off(),
    "box.glb": glb(),
    "tet.obj": obj([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)],
                   [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]),
    "pins.txt": "# the x = 0 side\n0 2 4 6\n",
    "not_a_mesh.txt": "hello\n",
    # Truncated files, cut inside their data.
    "cut_vertex.obj": obj()[:30],
    "cut_face.obj": obj()[:obj().index("f ") + 6] + "\n",
    "slash_face.obj": obj().replace("f 1 3 4 2", "f /1 3//2 4 2"),
    "cut.off": off()[:off().index("4 0 2")],
    "bad_header.off": off().replace("OFF\n8 6 0", "OFFx 0\n4000000000 6 0"),
    "cut.ply": ply_ascii()[:ply_ascii().index("end_header") + 40],
    "cut_binary.ply": ply_binary()[:-30],
    "cut_header.ply": ply_ascii()[:ply_ascii().index("element face")],
    "bad_header.ply": ply_ascii().replace("element vertex", "elemnt vertex"),
    "no_format.ply": ply_ascii().replace("format ascii 1.0\n", ""),
    "huge_count.ply": ply_ascii().replace("element face 6", "element face 4000000000"),
    "word_in_data.ply": ply_ascii().replace("4 0 4 6 2", "4 0 4 six 2"),
    "cut.stl": stl_ascii()[:300],
    "cut_binary.stl": stl_binary()[:-20],
    "cut.glb": glb()[:400],
    "cut.gltf": gltf()[:500],
    # Binary garbage with a mesh extension.
    "garbage.obj": GARBAGE,
    "garbage.ply": GARBAGE,
    "garbage.stl": GARBAGE,
    "garbage.glb": GARBAGE,
    "garbage.off": GARBAGE,
    # Non-finite coordinates.
    "nan.obj": obj(with_vertex(V, 3, (1, 1, NAN))),
    "inf.off": off(with_vertex(V, 5, (INF, 0, 1))),
    "nan_binary.ply": ply_binary(with_vertex(V, 6, (0, NAN, 1))),
    "inf_binary.stl": stl_binary(with_vertex(V, 7, (1, 1, -INF))),
    "nan.glb": glb(with_vertex(V, 2, (NAN, 1, 0))),
    # Face indices out of range.
    "index.obj": obj(faces=Q[:5] + [(1, 3, 7, 8)]),
    "index.off": off(faces=Q[:5] + [(1, 3, 7, 9)]),
    "index.ply": ply_ascii(faces=Q[:5] + [(1, 3, 7, 12)]),
    "index.glb": glb(tris=T[:11] + [(3, 7, 8)]),
    # Empty files.
    "empty.obj": "",
    "empty.off": "",
    "empty.ply": "",
    "empty.stl": "",
    "empty.glb": "",
    "comments_only.obj": "# exported by nothing\n\n",
    # Connectivity problems.
    "fin.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
    "pinched.obj": obj([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1),
                        (-1, 0, 0), (0, -1, 0), (0, 0, -1)],
                       [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3),
                        (0, 4, 5), (0, 6, 4), (0, 5, 6), (4, 6, 5)]),
    "flipped.obj": obj(faces=[(1, 3, 2, 0)] + Q[1:]),
    "zero_area.obj": obj(V + [(2, 0, 0)], Q + [(0, 1, 8)]),
    "reordered.obj": obj(PULLED, [Q[1], Q[0]] + Q[2:]),
    "rotated_quad.obj": obj(PULLED, [(2, 3, 1, 0)] + Q[1:]),
    # Pin lists.
    "pins_range.txt": "0 2\n4-8\n",
    "pins_garbage.txt": "0 2\n4 six\n",
    "pins_negative.txt": "-3\n",
    "pins_binary.txt": GARBAGE[:64],
    "pins_empty.txt": "# none\n",
    # A pose no solve reaches: pins.txt holds the x = 0 side, which the box
    # turned by 180 degrees squashes to a line at mid-time.
    "box_turned.obj": obj([(1 - x, 1 - y, z) for x, y, z in V]),
    # Regular file used as a directory in an output path.
    "regular_file": "not a directory\n",
}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "files")
    os.makedirs(out, exist_ok=True)
    for name, data in sorted(FILES.items()):
        with open(os.path.join(out, name), "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode())


if __name__ == "__main__":
    main()
