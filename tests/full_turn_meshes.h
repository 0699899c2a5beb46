// Procedural keyframes for the full-turn tests (issue 7): capped tubes bent
// into arcs, square bars twisted about their axis, and a two-triangle hinge.
// Every shape is closed and outward unless said otherwise, and every family
// shares one connectivity, so any two members are a keyframe pair. The
// analytic shapes double as exact in-betweens.
#pragma once

#include "mesh.h"

#include <vector>

namespace shellmorph {

//! A capped tube along +z, as samples/make_samples.py --tube builds it.
struct TubeShape {
  double length = 4.0;
  double radius = 0.5;
  int rings = 41;     //!< cross-sections along the length, both ends included
  int segments = 16;  //!< vertices around each cross-section
};

//! The tube with its centerline bent toward +x, in the x-z plane, into a
//! circular arc of the same length turning by `angle` (radians); the
//! cross-sections stay circles perpendicular to the centerline. Vertex
//! r * segments + j is segment j of ring r (ring 0 at z = 0); then the
//! centres of the z = 0 cap and of the far cap.
TriangleMesh bent_tube(double angle, const TubeShape& shape = {});

//! The tube's held end: ring 0 and its cap centre (samples/tube_pins.txt).
std::vector<int> tube_end_pins(const TubeShape& shape = {});

//! A square bar along +z, each side of its cross-section cut into a few
//! segments so that a section's area can be measured.
struct SquareBarShape {
  double length = 4.0;
  double width = 0.5;  //!< side of the square cross-section
  int sections = 33;   //!< cross-sections along the length, both ends included
  int per_side = 4;    //!< vertices per side of a section (corner included)
  int ring_size() const { return 4 * per_side; }
};

//! The bar twisted about its axis (the z axis) by `twist` radians in all:
//! section r at z turns by twist * z / length, counter-clockwise seen from
//! +z. Vertex r * ring_size + j is vertex j of section r, counter-clockwise
//! from the corner (w, -w), w = width / 2 (j = 0, per_side, ... are the
//! corners); then the centres of the z = 0 cap and of the far cap.
TriangleMesh twisted_bar(double twist, const SquareBarShape& shape = {});

//! The bar's held end: section 0 and its cap centre.
std::vector<int> bar_end_pins(const SquareBarShape& shape = {});

//! Vertex numbers of ring (section) r of a tube or bar whose rings hold
//! `ring_size` vertices each, in order around it.
std::vector<int> ring_vertices(int r, int ring_size);

//! An open hinge of two triangles, (0, 1, 2) and (1, 0, 3), on the edge
//! 0 -> 1 along x; triangle (0, 1, 2) lies in the x-y plane and the flap
//! vertex 3 is turned about the edge by `fold` radians from the flat
//! position (fold = 0: both triangles in the x-y plane, fold = +-pi: folded
//! onto each other). The flap is narrower than the other triangle, so no
//! fold puts vertex 3 on vertex 2. Folding toward the side the normals
//! point to (+z) makes a valley: the wedge's dihedral angle is wrap(-fold).
TriangleMesh hinge(double fold);

}  // namespace shellmorph
