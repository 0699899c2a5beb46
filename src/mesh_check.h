// Diagnosis of keyframe meshes with CGAL's Polygon Mesh Processing
// (`shellmorph check`, and the notes interpolate prints before solving):
// everything that is wrong or unusual about a mesh, counted, not only the
// first fatal problem that validation.h stops at. Face numbers are the
// file's own (MeshFile::source_face), vertex numbers the file's own (a
// welded vertex is named by its first file vertex), all counted from 0.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "mesh.h"

namespace shellmorph {

//! How many of something a mesh has, and the first one (-1 if none).
struct FirstAndCount {
  long long count = 0;
  int first = -1;  //!< file face or file vertex number
};

//! How many edges have a property, and the first one in file vertex numbers.
struct EdgesAndFirst {
  long long count = 0;
  std::pair<int, int> first{-1, -1};  //!< (from, to) as the first face on it runs
};

//! What inspect_mesh finds. Counts refer to the welded mesh that the solver
//! sees (vertices at bit-identical positions are one vertex).
struct MeshFindings {
  int file_vertices = 0;  //!< vertices in the file
  int file_faces = 0;     //!< polygons in the file
  int triangles = 0;      //!< after fan triangulation
  int vertices = 0;       //!< after welding

  int duplicated_vertices = 0;          //!< file vertices welded into an earlier one
  int near_duplicate_vertices = 0;      //!< welded vertices closer than kNearDuplicate to another
  FirstAndCount unreferenced_vertices;  //!< welded vertices on no triangle

  EdgesAndFirst non_manifold_edges;     //!< shared by more than two faces
  FirstAndCount non_manifold_vertices;  //!< split by CGAL's orienter: their faces form
                                        //!< several fans (also endpoints of the edges above)
  EdgesAndFirst inconsistent_edges;     //!< two faces run along it in the same direction
  FirstAndCount degenerate_faces;       //!< repeated vertex, collinear or below
                                        //!< validation's area threshold

  //! A CGAL surface could be built (after CGAL's orienter split non-manifold
  //! vertices and reoriented faces, if it had to); the fields below are
  //! meaningful only then.
  bool surface_built = false;
  int boundary_loops = 0;
  int components = 0;         //!< edge-connected components
  int closed_components = 0;  //!< components without boundary
  //! Signed volume of each closed component, in the order of their first
  //! triangle (the order ShellTopology::closed_components uses): positive
  //! means outward, negative inward.
  std::vector<double> closed_volumes;

  //! Self-intersections are looked for only on a manifold, finite surface
  //! (on a split one every touching pair would count).
  bool intersections_checked = false;
  long long self_intersections = 0;                //!< pairs of faces that intersect
  std::pair<int, int> first_intersection{-1, -1};  //!< smallest pair of file faces

  bool manifold() const {
    return non_manifold_edges.count == 0 && non_manifold_vertices.count == 0;
  }
  bool consistently_oriented() const { return inconsistent_edges.count == 0; }
  bool closed() const { return surface_built && boundary_loops == 0; }
  int outward_components() const;
  int inward_components() const;
};

//! Near-duplicates: distinct positions closer than this times the
//! bounding-box diagonal (the welding only merges bit-identical ones).
constexpr double kNearDuplicate = 1e-6;

//! Inspects a mesh as read by read_mesh (or made by make_mesh_file); never
//! throws for bad geometry or topology, which it counts instead.
//! \pre `file` is consistent (sizes and indices as read_mesh makes them).
//!      Non-finite coordinates are allowed but then self-intersections,
//!      volumes and near-duplicates are not looked for.
MeshFindings inspect_mesh(const MeshFile& file);

//! The verdict of `shellmorph check` on one file.
struct FileCheck {
  std::string path;
  bool loaded = false;  //!< read_mesh succeeded
  //! The first problem that makes the file unusable for interpolate (the
  //! error message interpolate would print), empty if usable.
  std::string problem;
  MeshFindings findings;  //!< meaningful if loaded
  //! For every file but the first: the connectivity differs from the first
  //! file's (message of check_same_connectivity), or "" when it matches.
  std::string connectivity_problem;
  bool connectivity_checked = false;  //!< false for the first file, or if either did not load

  bool usable() const { return loaded && problem.empty() && connectivity_problem.empty(); }
};

//! Loads, validates and inspects each file; the second and later files are
//! compared with the first. A file that fails to load is reported, not thrown.
std::vector<FileCheck> check_files(const std::vector<std::string>& paths);

//! Frames (indices into `frames`, ascending) whose surface, the triangles of
//! `mesh` at that frame's positions, intersects itself or has a collinear
//! triangle. Uses CGAL's box-intersection filter with exact predicates,
//! stopping at each frame's first intersection, the frames shared among up
//! to `threads` threads (no TBB here; the same result for every count).
//! \pre `mesh` is validated (manifold, oriented); every frame has
//!      mesh.vertex_count() finite positions.
std::vector<int> self_intersecting_frames(const TriangleMesh& mesh,
                                          const std::vector<std::vector<Vec3>>& frames,
                                          int threads = 1);

//! "3, 7-9, 12": a sorted list of frame numbers with runs shortened.
std::string format_frame_list(const std::vector<int>& frames);

}  // namespace shellmorph
