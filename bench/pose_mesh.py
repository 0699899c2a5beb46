#!/usr/bin/env python3
"""A keyframe pair for bench/scale.sh from one closed mesh: the mesh itself
and the mesh bent or twisted about its bounding box's longest axis, written as
OBJ files with the same face list, plus a pin file (the vertices in the lowest
5 % along that axis).

    python3 bench/pose_mesh.py IN.off SOURCE.obj TARGET.obj PINS.txt --bend DEGREES
    python3 bench/pose_mesh.py IN.off SOURCE.obj TARGET.obj PINS.txt --twist DEGREES

--bend bends the axis into a circular arc of the same length, like the tubes
of samples/make_samples.py: cross-sections stay perpendicular to it and
straight; the bend is toward the box's second-longest axis. --twist turns the
cross-section at height s about the axis by DEGREES * s / length.
"""
import math
import sys


def read_off(path):
    """Vertices and faces of an OFF file: one element a line, # comments."""
    with open(path) as f:
        lines = [w for w in (line.split("#", 1)[0].split() for line in f) if w]
    if not lines or not lines[0][0].endswith("OFF"):
        sys.exit("%s: not an OFF file" % path)
    head = lines[0][1:] or lines[1]
    nv, nf = int(head[0]), int(head[1])
    body = lines[1:] if lines[0][1:] else lines[2:]
    verts = [tuple(float(w) for w in line[:3]) for line in body[:nv]]
    faces = [tuple(int(w) for w in line[1:1 + int(line[0])]) for line in body[nv:nv + nf]]
    return verts, faces


def frame(verts):
    """Axes sorted by extent (longest first), the box's low corner and extents."""
    low = [min(v[i] for v in verts) for i in range(3)]
    high = [max(v[i] for v in verts) for i in range(3)]
    extent = [h - l for h, l in zip(high, low)]
    axes = sorted(range(3), key=lambda i: -extent[i])
    return axes, low, extent


def pose(verts, mode, degrees):
    axes, low, extent = frame(verts)
    a, b, c = axes
    length = extent[a]
    centre_b = low[b] + extent[b] / 2
    centre_c = low[c] + extent[c] / 2
    angle = math.radians(degrees)
    out = []
    for v in verts:
        s, u, w = v[a] - low[a], v[b] - centre_b, v[c] - centre_c
        if mode == "--bend":
            if abs(angle) < 1e-15:
                ns, nu, nw = s, u, w
            else:
                radius = length / angle
                theta = s / radius
                nu = radius * (1 - math.cos(theta)) + u * math.cos(theta)
                ns = radius * math.sin(theta) - u * math.sin(theta)
                nw = w
        else:
            phi = angle * s / length
            ns = s
            nu = u * math.cos(phi) - w * math.sin(phi)
            nw = u * math.sin(phi) + w * math.cos(phi)
        p = [0.0, 0.0, 0.0]
        p[a], p[b], p[c] = ns + low[a], nu + centre_b, nw + centre_c
        out.append(tuple(p))
    pins = [i for i, v in enumerate(verts) if v[a] - low[a] <= 0.05 * length]
    return out, pins


def write_obj(path, comment, verts, faces):
    with open(path, "w", newline="\n") as f:
        f.write("# %s\n" % comment)
        for v in verts:
            f.write("v %r %r %r\n" % v)
        for face in faces:
            f.write("f %s\n" % " ".join(str(i + 1) for i in face))


def main():
    if len(sys.argv) != 7 or sys.argv[5] not in ("--bend", "--twist"):
        sys.exit(__doc__)
    path, source, target, pins_path, mode, degrees = sys.argv[1:]
    verts, faces = read_off(path)
    posed, pins = pose(verts, mode, float(degrees))
    write_obj(source, "%s as OBJ" % path, verts, faces)
    write_obj(target, "%s posed with %s %s" % (path, mode, degrees), posed, faces)
    with open(pins_path, "w", newline="\n") as f:
        f.write("# the lowest 5 %% of %s along its longest axis\n" % path)
        f.write("\n".join(str(i) for i in pins) + "\n")


if __name__ == "__main__":
    main()
