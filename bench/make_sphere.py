#!/usr/bin/env python3
"""A keyframe pair for bench/scale.sh: an icosphere and the same sphere
squashed to 60 % of its height, widened by 1/sqrt(0.6) so its volume stays
the same. No pins: shellmorph then places each frame by rigid interpolation.

    python3 bench/make_sphere.py SUBDIVISIONS SOURCE.obj TARGET.obj
        (5 subdivisions: 10242 vertices)
"""
import math
import sys

SQUASH = 0.6


def icosphere(subdivisions):
    t = (1 + math.sqrt(5)) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0),
             (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
             (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
             (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
             (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [normalize(v) for v in verts]
    for _ in range(subdivisions):
        middle = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in middle:
                middle[key] = len(verts)
                verts.append(normalize(tuple((p + q) / 2 for p, q in zip(verts[a], verts[b]))))
            return middle[key]

        refined = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            refined += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = refined
    return verts, faces


def normalize(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)


def write_obj(path, comment, verts, faces):
    with open(path, "w", newline="\n") as f:
        f.write("# %s\n" % comment)
        for v in verts:
            f.write("v %r %r %r\n" % tuple(float(c) for c in v))
        for face in faces:
            f.write("f %d %d %d\n" % tuple(i + 1 for i in face))


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    verts, faces = icosphere(int(sys.argv[1]))
    widen = 1 / math.sqrt(SQUASH)
    squashed = [(x * widen, y * widen, z * SQUASH) for x, y, z in verts]
    write_obj(sys.argv[2], "unit icosphere, %d vertices" % len(verts), verts, faces)
    write_obj(sys.argv[3], "the icosphere squashed to %g of its height, same volume" % SQUASH,
              squashed, faces)


if __name__ == "__main__":
    main()
