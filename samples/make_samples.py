#!/usr/bin/env python3
"""Writes the shellmorph samples: small keyframe pairs a new user can run at once.

    python3 samples/make_samples.py [OUTDIR]     (default: the samples folder)
    python3 samples/make_samples.py --tube RINGS SEGMENTS DEGREES OUT.obj
        one tube of another resolution (benchmarks); its pins are the first
        ring and the first cap centre: 0..SEGMENTS-1 and RINGS*SEGMENTS

Everything is computed here from a few parameters, so the files are exactly
reproducible; the test suite checks that the committed samples match this
script's output.
"""
import math
import os
import sys

# Tube: a capped cylinder along +z, bent in the x-z plane toward +x.
TUBE_LENGTH = 4.0
TUBE_RADIUS = 0.5
TUBE_RINGS = 41        # cross-sections along the length
TUBE_SEGMENTS = 16     # vertices around each cross-section


def fmt(x):
    """Shortest round-trip text of a float, with -0 written as 0."""
    if x == 0:
        x = 0.0
    return repr(float(x))


def write_obj(path, header, vertices, faces):
    with open(path, "w", newline="\n") as f:
        for line in header:
            f.write("# %s\n" % line)
        for v in vertices:
            f.write("v %s %s %s\n" % tuple(fmt(c) for c in v))
        for face in faces:
            f.write("f %s\n" % " ".join(str(i + 1) for i in face))


def write_pins(path, header, indices):
    with open(path, "w", newline="\n") as f:
        for line in header:
            f.write("# %s\n" % line)
        f.write("%s\n" % " ".join(str(i) for i in indices))


def box(pull=0.0):
    """Unit cube [0,1]^3 with the +x face moved out by `pull`; outward quads."""
    v = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
    v = [(x + pull if x == 1 else x, y, z) for (x, y, z) in v]
    # vertex number = x + 2y + 4z
    quads = [(0, 2, 3, 1), (4, 5, 7, 6),   # z = 0, z = 1
             (0, 1, 5, 4), (2, 6, 7, 3),   # y = 0, y = 1
             (0, 4, 6, 2), (1, 3, 7, 5)]   # x = 0, x = 1
    return v, quads


def tube_point(s, u, v, angle):
    """Point at arc length s with cross-section offset (u, v) on the tube whose
    centerline is bent by `angle` (radians) into a circular arc of the same
    length; cross-sections stay perpendicular to the centerline."""
    if abs(angle) < 1e-15:
        return (u, v, s)
    radius = TUBE_LENGTH / angle
    theta = s / radius
    # centerline (R(1 - cos), 0, R sin), its in-plane normal (cos, 0, -sin)
    cx, cz = radius * (1 - math.cos(theta)), radius * math.sin(theta)
    return (cx + u * math.cos(theta), v, cz - u * math.sin(theta))


def tube(angle_degrees, rings=TUBE_RINGS, segments=TUBE_SEGMENTS):
    """Capped tube, rings of TUBE_SEGMENTS vertices plus one centre per cap.
    Vertices: ring r (0 at z = 0), segment j at index r*SEGMENTS + j; then the
    centres of the z = 0 and the far cap."""
    angle = math.radians(angle_degrees)
    verts = []
    for r in range(rings):
        s = TUBE_LENGTH * r / (rings - 1)
        for j in range(segments):
            phi = 2 * math.pi * j / segments
            verts.append(tube_point(s, TUBE_RADIUS * math.cos(phi), TUBE_RADIUS * math.sin(phi), angle))
    start_cap = len(verts)
    verts.append(tube_point(0.0, 0.0, 0.0, angle))
    end_cap = len(verts)
    verts.append(tube_point(TUBE_LENGTH, 0.0, 0.0, angle))

    faces = []
    n = segments
    for r in range(rings - 1):
        for j in range(n):
            a, b = r * n + j, r * n + (j + 1) % n
            c, d = a + n, b + n
            faces.append((a, b, d))      # outward: counter-clockwise seen from outside
            faces.append((a, d, c))
    last = (rings - 1) * n
    for j in range(n):
        faces.append((start_cap, (j + 1) % n, j))
        faces.append((end_cap, last + j, last + (j + 1) % n))
    return verts, faces


def main():
    if len(sys.argv) == 6 and sys.argv[1] == "--tube":
        rings, segments, degrees = int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
        v, f = tube(degrees, rings, segments)
        write_obj(sys.argv[5], ["capped tube, %d rings of %d, bent by %g degrees" % (rings, segments, degrees)], v, f)
        return
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    os.makedirs(out, exist_ok=True)
    made_by = "made by samples/make_samples.py; do not edit"

    v, f = box()
    write_obj(os.path.join(out, "box.obj"), ["unit box, 8 vertices", made_by], v, f)
    v, f = box(pull=0.5)
    write_obj(os.path.join(out, "box_pulled.obj"),
              ["unit box with its +x face pulled out by 0.5", made_by], v, f)
    write_pins(os.path.join(out, "box_pins.txt"),
               ["the box's x = 0 face (vertices 0, 2, 4, 6)", made_by], [0, 2, 4, 6])

    for degrees in (0, 45, 90, 180):
        v, f = tube(degrees)
        name = "tube.obj" if degrees == 0 else "tube_bent%d.obj" % degrees
        what = "straight" if degrees == 0 else "bent by %d degrees" % degrees
        write_obj(os.path.join(out, name),
                  ["capped tube, length %g, radius %g, %s (centerline arc of the same length)"
                   % (TUBE_LENGTH, TUBE_RADIUS, what), made_by], v, f)
    pins = list(range(TUBE_SEGMENTS)) + [TUBE_RINGS * TUBE_SEGMENTS]
    write_pins(os.path.join(out, "tube_pins.txt"),
               ["the tube's z = 0 end: first ring and its cap centre", made_by], pins)


if __name__ == "__main__":
    main()
