#include "mesh_check.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mesh_io.h"
#include "test_meshes.h"

namespace shellmorph {
namespace {

//! `mesh` with a copy of itself moved by `offset` (vertices and triangles appended).
TriangleMesh with_copy(const TriangleMesh& mesh, const Vec3& offset) {
  TriangleMesh both = mesh;
  for (const Vec3& p : mesh.positions) both.positions.push_back(p + offset);
  for (const Triangle& t : mesh.triangles)
    both.triangles.push_back(
        {t[0] + mesh.vertex_count(), t[1] + mesh.vertex_count(), t[2] + mesh.vertex_count()});
  return both;
}

TriangleMesh flipped(TriangleMesh mesh) {
  for (Triangle& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

MeshFindings inspect(const TriangleMesh& mesh) {
  return inspect_mesh(make_mesh_file("mesh.obj", mesh));
}

TEST(MeshCheckInspect, ClosedOutwardBoxIsClean) {
  const MeshFindings f = inspect(unit_box());
  EXPECT_EQ(f.file_vertices, 8);
  EXPECT_EQ(f.file_faces, 12);
  EXPECT_EQ(f.triangles, 12);
  EXPECT_TRUE(f.surface_built);
  EXPECT_TRUE(f.closed());
  EXPECT_EQ(f.boundary_loops, 0);
  EXPECT_EQ(f.components, 1);
  EXPECT_EQ(f.closed_components, 1);
  ASSERT_EQ(f.closed_volumes.size(), 1u);
  EXPECT_NEAR(f.closed_volumes[0], 1.0, 1e-12);
  EXPECT_EQ(f.outward_components(), 1);
  EXPECT_TRUE(f.manifold());
  EXPECT_TRUE(f.consistently_oriented());
  EXPECT_TRUE(f.intersections_checked);
  EXPECT_EQ(f.self_intersections, 0);
  EXPECT_EQ(f.degenerate_faces.count, 0);
  EXPECT_EQ(f.duplicated_vertices, 0);
  EXPECT_EQ(f.near_duplicate_vertices, 0);
  EXPECT_EQ(f.unreferenced_vertices.count, 0);
}

TEST(MeshCheckInspect, BoxWithoutOneSideIsOpenWithOneBoundaryLoop) {
  TriangleMesh box = unit_box();
  box.triangles.resize(10);  // the x = 1 side removed
  const MeshFindings f = inspect(box);
  EXPECT_FALSE(f.closed());
  EXPECT_EQ(f.boundary_loops, 1);
  EXPECT_EQ(f.components, 1);
  EXPECT_EQ(f.closed_components, 0);
  EXPECT_TRUE(f.closed_volumes.empty());
}

TEST(MeshCheckInspect, InwardBoxIsConsistentButInward) {
  const MeshFindings f = inspect(flipped(unit_box()));
  EXPECT_TRUE(f.consistently_oriented());
  EXPECT_EQ(f.inward_components(), 1);
  EXPECT_EQ(f.outward_components(), 0);
}

TEST(MeshCheckInspect, SeparateBoxesAreTwoClosedComponentsInOrder) {
  TriangleMesh boxes = with_copy(unit_box(), Vec3(3, 0, 0));
  // The second box twice as large: its volume tells the order.
  for (int v = 8; v < 16; ++v)
    boxes.positions[v] = Vec3(3, 0, 0) + 2 * (boxes.positions[v] - Vec3(3, 0, 0));
  const MeshFindings f = inspect(boxes);
  EXPECT_EQ(f.components, 2);
  EXPECT_EQ(f.closed_components, 2);
  ASSERT_EQ(f.closed_volumes.size(), 2u);
  EXPECT_NEAR(f.closed_volumes[0], 1.0, 1e-12);
  EXPECT_NEAR(f.closed_volumes[1], 8.0, 1e-12);
  EXPECT_EQ(f.self_intersections, 0);
}

TEST(MeshCheckInspect, OverlappingBoxesSelfIntersect) {
  const MeshFindings f = inspect(with_copy(unit_box(), Vec3(0.5, 0.5, 0.5)));
  EXPECT_TRUE(f.intersections_checked);
  EXPECT_GT(f.self_intersections, 0);
  EXPECT_LT(f.first_intersection.first, 12) << "a face of the first box";
  EXPECT_GE(f.first_intersection.second, 12) << "a face of the second box";
}

TEST(MeshCheckInspect, IntersectionsAreNamedByFileFace) {
  // Quads: file face numbers are half the triangle numbers.
  std::vector<Vec3> positions;
  std::vector<std::vector<int>> quads;
  const TriangleMesh boxes = with_copy(unit_box(), Vec3(0.5, 0.5, 0.5));
  positions = boxes.positions;
  for (std::size_t t = 0; t < boxes.triangles.size(); t += 2) {
    const Triangle& a = boxes.triangles[t];
    const Triangle& b = boxes.triangles[t + 1];
    // unit_box's triangle pairs share an edge; the quad is a's corners plus b's new one.
    int extra = -1;
    for (const int v : b)
      if (v != a[0] && v != a[1] && v != a[2]) extra = v;
    quads.push_back({a[0], a[1], extra, a[2]});
  }
  const MeshFile file = make_mesh_file("quads.obj", positions, quads);
  const MeshFindings f = inspect_mesh(file);
  EXPECT_EQ(f.file_faces, 12);
  EXPECT_EQ(f.triangles, 24);
  EXPECT_GT(f.self_intersections, 0);
  EXPECT_LT(f.first_intersection.second, 12);
}

TEST(MeshCheckInspect, FlippedTriangleMakesThreeInconsistentEdges) {
  TriangleMesh box = unit_box();
  std::swap(box.triangles[0][1], box.triangles[0][2]);  // (0, 1, 2)
  const MeshFindings f = inspect(box);
  EXPECT_FALSE(f.consistently_oriented());
  EXPECT_EQ(f.inconsistent_edges.count, 3);
  EXPECT_EQ(f.inconsistent_edges.first, std::make_pair(0, 1));
  EXPECT_TRUE(f.manifold());
}

TEST(MeshCheckInspect, EdgeOnThreeFacesIsNonManifold) {
  TriangleMesh fin;
  fin.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1)};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const MeshFindings f = inspect(fin);
  EXPECT_FALSE(f.manifold());
  EXPECT_EQ(f.non_manifold_edges.count, 1);
  EXPECT_EQ(f.non_manifold_edges.first, std::make_pair(0, 1));
}

TEST(MeshCheckInspect, TetrahedraSharingOneVertexAreNonManifoldThere) {
  // The second tetrahedron is the first reflected through its vertex 0, the
  // origin, with its triangles flipped to stay outward: vertex 0 welds.
  TriangleMesh tets = tetrahedron();
  const TriangleMesh reflected = flipped(tetrahedron());
  for (const Vec3& p : reflected.positions) tets.positions.push_back(-p);
  for (const Triangle& t : reflected.triangles)
    tets.triangles.push_back({t[0] + 4, t[1] + 4, t[2] + 4});
  const MeshFile file = make_mesh_file("pinched.obj", tets);
  ASSERT_EQ(file.mesh.vertex_count(), 7);
  const MeshFindings f = inspect_mesh(file);
  EXPECT_EQ(f.duplicated_vertices, 1);
  EXPECT_EQ(f.non_manifold_edges.count, 0);
  EXPECT_EQ(f.non_manifold_vertices.count, 1);
  EXPECT_EQ(f.non_manifold_vertices.first, 0);
  EXPECT_FALSE(f.manifold());
  EXPECT_FALSE(f.intersections_checked) << "the split surface would touch itself at vertex 0";
}

TEST(MeshCheckInspect, DegenerateFacesAreCountedAndTheFirstNamed) {
  TriangleMesh box = unit_box();
  box.positions.push_back(Vec3(2, 0, 0));  // 8: on the line through vertices 0 and 1
  box.triangles.push_back({0, 1, 8});      // collinear
  box.triangles.push_back({1, 1, 8});      // a repeated vertex
  const MeshFindings f = inspect(box);
  EXPECT_EQ(f.degenerate_faces.count, 2);
  EXPECT_EQ(f.degenerate_faces.first, 12);
}

TEST(MeshCheckInspect, BitIdenticalVerticesAreCountedAsWelded) {
  // Every triangle with its own three vertices, as STL files have them.
  const TriangleMesh box = unit_box();
  TriangleMesh soup;
  for (const Triangle& t : box.triangles) {
    const int first = soup.vertex_count();
    for (const int v : t) soup.positions.push_back(box.positions[v]);
    soup.triangles.push_back({first, first + 1, first + 2});
  }
  const MeshFindings f = inspect(soup);
  EXPECT_EQ(f.file_vertices, 36);
  EXPECT_EQ(f.vertices, 8);
  EXPECT_EQ(f.duplicated_vertices, 28);
  EXPECT_TRUE(f.closed());
  EXPECT_EQ(f.near_duplicate_vertices, 0);
}

TEST(MeshCheckInspect, NearDuplicateVerticesAreCountedNotWelded) {
  TriangleMesh box = unit_box();
  box.positions.push_back(box.positions[7] + Vec3(1e-9, 0, 0));  // 8
  for (Triangle& t : box.triangles) {
    if (t[1] == 7) t[1] = 8;  // (5, 7, 6) now uses the near copy: a crack
  }
  const MeshFindings f = inspect(box);
  EXPECT_EQ(f.duplicated_vertices, 0);
  EXPECT_EQ(f.near_duplicate_vertices, 2) << "vertex 7 and its copy";
  EXPECT_FALSE(f.closed());
}

TEST(MeshCheckInspect, UnreferencedVerticesAreCountedWithTheFirst) {
  TriangleMesh box = unit_box();
  box.positions.push_back(Vec3(5, 5, 5));
  box.positions.push_back(Vec3(6, 5, 5));
  const MeshFindings f = inspect(box);
  EXPECT_EQ(f.unreferenced_vertices.count, 2);
  EXPECT_EQ(f.unreferenced_vertices.first, 8);
  EXPECT_TRUE(f.closed()) << "vertices on no face do not open the surface";
}

TEST(MeshCheckFiles, EveryFileIsCheckedAndTheFirstIsTheReference) {
  const std::string box =
      write_temp_file("check_box.off",
                      "OFF\n8 12 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
                      "3 0 2 1\n3 1 2 3\n3 4 5 6\n3 5 7 6\n3 0 1 4\n3 1 5 4\n"
                      "3 2 6 3\n3 3 6 7\n3 0 4 2\n3 2 4 6\n3 1 3 5\n3 3 7 5\n");
  const std::string tet = write_temp_file(
      "check_tet.off",
      "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  const std::string missing = temp_dir() + "/check_missing.obj";
  const std::vector<FileCheck> checks = check_files({box, missing, tet, box});
  ASSERT_EQ(checks.size(), 4u);
  EXPECT_TRUE(checks[0].usable());
  EXPECT_FALSE(checks[0].connectivity_checked);
  EXPECT_FALSE(checks[1].loaded);
  EXPECT_NE(checks[1].problem.find("check_missing.obj: cannot open"), std::string::npos)
      << checks[1].problem;
  EXPECT_TRUE(checks[2].loaded);
  EXPECT_TRUE(checks[2].problem.empty()) << checks[2].problem;
  EXPECT_TRUE(checks[2].connectivity_checked);
  EXPECT_NE(checks[2].connectivity_problem.find("check_tet.off: has 4 vertices"), std::string::npos)
      << checks[2].connectivity_problem;
  EXPECT_FALSE(checks[2].usable());
  EXPECT_TRUE(checks[3].usable());
  EXPECT_TRUE(checks[3].connectivity_checked);
}

TEST(MeshCheckFiles, UnusableMeshIsInspectedAnyway) {
  const std::string fin = write_temp_file(
      "check_fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  const std::vector<FileCheck> checks = check_files({fin});
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_TRUE(checks[0].loaded);
  EXPECT_FALSE(checks[0].usable());
  EXPECT_NE(checks[0].problem.find("check_fin.obj: edge (0, 1) is shared by 3 faces"),
            std::string::npos)
      << checks[0].problem;
  EXPECT_EQ(checks[0].findings.non_manifold_edges.count, 1);
}

TEST(MeshCheckFrames, OnlyFramesThatPassThroughThemselvesAreListed) {
  const TriangleMesh tet = tetrahedron();
  std::vector<std::vector<Vec3>> frames(4, tet.positions);
  frames[1][3] = Vec3(0.2, 0.2, 0.5);   // still a tetrahedron
  frames[2][3] = Vec3(0.2, 0.2, -0.5);  // the apex pushed through the base: inverted, but
                                        // a flat fold-through does not intersect
  frames[3][3] = Vec3(0.2, 0.2, 0.0);   // the apex on the base plane: faces overlap
  const std::vector<int> hits = self_intersecting_frames(tet, frames);
  EXPECT_EQ(hits, std::vector<int>({3}));
}

TEST(MeshCheckFrames, OverlappingCopiesAreListed) {
  const TriangleMesh boxes = with_copy(unit_box(), Vec3(3, 0, 0));
  std::vector<std::vector<Vec3>> frames;
  for (const double x : {3.0, 2.0, 0.5, 0.2, 1.5}) {
    std::vector<Vec3> frame = boxes.positions;
    for (int v = 8; v < 16; ++v) frame[v] = boxes.positions[v - 8] + Vec3(x, 0.1, 0.1);
    frames.push_back(frame);
  }
  EXPECT_EQ(self_intersecting_frames(boxes, frames), std::vector<int>({2, 3}));
}

// The frames are shared among threads: any count, more threads than frames
// too, lists the same frames in order.
TEST(MeshCheckFrames, EveryThreadCountListsTheSameFrames) {
  const TriangleMesh boxes = with_copy(unit_box(), Vec3(3, 0, 0));
  std::vector<std::vector<Vec3>> frames;
  std::vector<int> expected;
  for (int k = 0; k < 11; ++k) {
    const double x = (k % 3 == 1) ? 0.5 : 2.0;  // frames 1, 4, 7, 10 overlap
    if (x < 1) expected.push_back(k);
    std::vector<Vec3> frame = boxes.positions;
    for (int v = 8; v < 16; ++v) frame[v] = boxes.positions[v - 8] + Vec3(x, 0.1, 0.1);
    frames.push_back(frame);
  }
  for (const int threads : {1, 2, 3, 16})
    EXPECT_EQ(self_intersecting_frames(boxes, frames, threads), expected) << threads;
  EXPECT_TRUE(self_intersecting_frames(boxes, {}, 2).empty());
}

TEST(MeshCheckFrames, FrameListsShortenRuns) {
  EXPECT_EQ(format_frame_list({}), "");
  EXPECT_EQ(format_frame_list({4}), "4");
  EXPECT_EQ(format_frame_list({7, 8, 9, 12}), "7-9, 12");
  EXPECT_EQ(format_frame_list({1, 3, 4}), "1, 3-4");
}

}  // namespace
}  // namespace shellmorph
