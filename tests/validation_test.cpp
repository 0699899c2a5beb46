#include "validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "errors.h"
#include "mesh_io.h"
#include "test_meshes.h"

namespace shellmorph {
namespace {

MeshFile box_file(const std::string& path = "box.obj") { return make_mesh_file(path, unit_box()); }

//! A flat grid of n × n vertices, two triangles per cell.
TriangleMesh grid(int n) {
  TriangleMesh mesh;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) mesh.positions.emplace_back(x, y, 0.01 * ((x * y) % 7));
  }
  for (int y = 0; y + 1 < n; ++y) {
    for (int x = 0; x + 1 < n; ++x) {
      const int v = y * n + x;
      mesh.triangles.push_back({v, v + 1, v + n + 1});
      mesh.triangles.push_back({v, v + n + 1, v + n});
    }
  }
  return mesh;
}

TEST(ValidationMesh, ClosedMeshesPass) {
  EXPECT_NO_THROW(validate_mesh(box_file()));
  EXPECT_NO_THROW(validate_mesh(make_mesh_file("tet.off", tetrahedron())));
}

TEST(ValidationMesh, OpenMeshPasses) {
  TriangleMesh box = unit_box();
  box.triangles.pop_back();
  box.triangles.pop_back();
  EXPECT_NO_THROW(validate_mesh(make_mesh_file("open.obj", box)));
}

TEST(ValidationMesh, LargeGridPassesQuickly) {
  // 90k vertices: would take minutes if any check were quadratic.
  EXPECT_NO_THROW(validate_mesh(make_mesh_file("grid.ply", grid(300))));
}

TEST(ValidationMesh, EmptyMesh) {
  MeshFile file;
  file.path = "empty.obj";
  expect_error_containing<TopologyError>(
      [&] { validate_mesh(file); }, {"empty.obj: empty mesh (expected at least one triangle)"});
}

TEST(ValidationMesh, NonFiniteCoordinateIsAnInputError) {
  TriangleMesh box = unit_box();
  box.positions[4].x() = std::numeric_limits<double>::quiet_NaN();
  const MeshFile file = make_mesh_file("nan.obj", box);
  try {
    validate_mesh(file);
    ADD_FAILURE() << "no exception";
  } catch (const TopologyError& error) {
    ADD_FAILURE() << "expected an InputError, not a TopologyError: " << error.what();
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(),
                 "nan.obj: vertex 4 has a non-finite coordinate (nan, 0, 1) (expected finite "
                 "numbers)");
  }
}

TEST(ValidationMesh, RepeatedVertex) {
  TriangleMesh box = unit_box();
  box.triangles[5] = {1, 5, 1};
  expect_error_containing<TopologyError>([&] { validate_mesh(make_mesh_file("rep.obj", box)); },
                                         {"rep.obj: face 5 uses vertex 1 twice"});
}

TEST(ValidationMesh, VerticesWeldedTogetherInOneTriangle) {
  TriangleMesh tet = tetrahedron();
  tet.positions.push_back(tet.positions[1]);  // vertex 4 welds into vertex 1
  tet.triangles[3] = {4, 2, 1};
  expect_error_containing<TopologyError>(
      [&] { validate_mesh(make_mesh_file("weld.obj", tet)); },
      {"weld.obj: face 3 has vertices 1 and 4 at the same position"});
}

TEST(ValidationMesh, ZeroAreaNamesFileFace) {
  // Face 1 of the file is a quad whose second fan triangle is degenerate.
  const MeshFile file = make_mesh_file(
      "sliver.off", {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(2, 2, 0), Vec3(0, 1, 0)},
      {{0, 1, 2}, {0, 2, 3, 4}});
  expect_error_containing<TopologyError>(
      [&] { validate_mesh(file); },
      {"sliver.off: face 1 has zero area (area 0", "expected a non-degenerate triangle"});
}

TEST(ValidationMesh, EdgeSharedByThreeFaces) {
  TriangleMesh box = unit_box();
  box.positions.emplace_back(0.5, 0.5, -1);  // vertex 8, a fin below edge (1, 2)
  box.triangles.push_back({1, 2, 8});
  expect_error_containing<TopologyError>(
      [&] { validate_mesh(make_mesh_file("fin.obj", box)); },
      {"fin.obj: edge (1, 2) is shared by 3 faces (0, 1, 12) (expected at most 2: a manifold "
       "surface)"});
}

TEST(ValidationMesh, InconsistentOrientation) {
  TriangleMesh box = unit_box();
  box.triangles[7] = {3, 7, 6};  // flipped
  expect_error_containing<TopologyError>(
      [&] { validate_mesh(make_mesh_file("flip.obj", box)); },
      {"flip.obj: faces ", " are oriented inconsistently along edge (",
       "(expected a consistently oriented surface)"});
}

TEST(ValidationMesh, InconsistentOrientationNamesBothFaces) {
  TriangleMesh tet = tetrahedron();
  tet.triangles[0] = {0, 1, 2};
  expect_error_containing<TopologyError>(
      [&] { validate_mesh(make_mesh_file("tet.obj", tet)); },
      {"tet.obj: faces 0 and 1 are oriented inconsistently along edge (0, 1)"});
}

TEST(ValidationMesh, TwoTetrahedraSharingAVertex) {
  TriangleMesh mesh = tetrahedron();
  const int n = mesh.vertex_count();
  for (int v = 1; v < 4; ++v) mesh.positions.push_back(-mesh.positions[v]);
  // Mirrored through the origin: the orientation flips back with the mirror.
  const auto mirrored = [n](int v) { return v == 0 ? 0 : v + n - 1; };
  for (int t = 0; t < 4; ++t) {
    const Triangle tri = mesh.triangles[t];
    mesh.triangles.push_back({mirrored(tri[0]), mirrored(tri[2]), mirrored(tri[1])});
  }
  const MeshFile file = make_mesh_file("bowtie.obj", mesh);
  expect_error_containing<TopologyError>(
      [&] { validate_mesh(file); },
      {"bowtie.obj: vertex 0 is non-manifold: its faces form 2 separate fans"});
}

TEST(ValidationMesh, MessagesUseFileVertexNumbers) {
  // File vertices 0 and 1 weld, so welded vertex 1 is file vertex 2.
  const MeshFile file =
      make_mesh_file("seam.obj", {Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)},
                     {{0, 2, 3}, {1, 2, 3}});
  ASSERT_EQ(file.welded_index, (std::vector<int>{0, 0, 1, 2}));
  expect_error_containing<TopologyError>(
      [&] { validate_mesh(file); },
      {"seam.obj: faces 0 and 1 are oriented inconsistently along edge (0, 2)"});
}

TEST(ValidationConnectivity, SameMeshInAnotherPosePasses) {
  TriangleMesh moved = unit_box();
  for (Vec3& p : moved.positions) p = 2.0 * p + Vec3(1, 2, 3);
  EXPECT_NO_THROW(check_same_connectivity(box_file("a.obj"), make_mesh_file("b.obj", moved)));
}

TEST(ValidationConnectivity, DifferentVertexCounts) {
  TriangleMesh bigger = unit_box();
  bigger.positions.emplace_back(5, 5, 5);
  expect_error_containing<TopologyError>(
      [&] { check_same_connectivity(box_file("a.obj"), make_mesh_file("b.obj", bigger)); },
      {"b.obj: has 9 vertices, a.obj has 8 (expected the same mesh in another pose)"});
}

TEST(ValidationConnectivity, DifferentTriangleCounts) {
  TriangleMesh fewer = unit_box();
  fewer.triangles.pop_back();
  expect_error_containing<TopologyError>(
      [&] { check_same_connectivity(box_file("a.obj"), make_mesh_file("b.obj", fewer)); },
      {"b.obj: has 11 triangles, a.obj has 12"});
}

TEST(ValidationConnectivity, FirstDifferingFaceWithBothTriples) {
  TriangleMesh other = unit_box();
  other.triangles[3] = {7, 6, 5};
  expect_error_containing<TopologyError>(
      [&] { check_same_connectivity(box_file("a.obj"), make_mesh_file("b.obj", other)); },
      {"b.obj: face 3 is (7, 6, 5), a.obj face 3 is (5, 7, 6)"});
}

TEST(ValidationConnectivity, WeldedLayoutsMayDiffer) {
  // A target split at seams (glTF) matches a welded source (OBJ).
  const TriangleMesh box = unit_box();
  std::vector<Vec3> split;
  std::vector<std::vector<int>> faces;
  for (const Triangle& t : box.triangles) {
    const int base = static_cast<int>(split.size());
    for (int v : t) split.push_back(box.positions[v]);
    faces.push_back({base, base + 1, base + 2});
  }
  const MeshFile target = make_mesh_file("b.gltf", split, faces);
  EXPECT_EQ(target.mesh.vertex_count(), 8);
  // Welding renumbers by first occurrence, which follows the face order here.
  const MeshFile source = make_mesh_file("a.obj", target.mesh);
  EXPECT_NO_THROW(check_same_connectivity(source, target));
}

}  // namespace
}  // namespace shellmorph
