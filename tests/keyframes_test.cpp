#include "keyframes.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "errors.h"
#include "mesh_io.h"
#include "test_meshes.h"

namespace shellmorph {
namespace {

TriangleMesh flipped(TriangleMesh mesh) {
  for (Triangle& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

TriangleMesh moved(TriangleMesh mesh, const Vec3& offset) {
  for (Vec3& p : mesh.positions) p += offset;
  return mesh;
}

std::vector<std::string> notes_for(const TriangleMesh& a, const TriangleMesh& b,
                                   bool volume_requested = false) {
  return keyframe_notes(make_mesh_file("a.obj", a), make_mesh_file("b.obj", b), volume_requested);
}

//! The one note containing `fragment`; fails unless there is exactly one.
std::string only_note_with(const std::vector<std::string>& notes, const std::string& fragment) {
  std::vector<std::string> found;
  for (const std::string& note : notes)
    if (note.find(fragment) != std::string::npos) found.push_back(note);
  EXPECT_EQ(found.size(), 1u) << "notes with '" << fragment << "': " << found.size();
  return found.empty() ? "" : found.front();
}

void expect_well_formed(const std::vector<std::string>& notes) {
  std::set<std::string> seen;
  for (const std::string& note : notes) {
    EXPECT_TRUE(note.rfind("warning: ", 0) == 0 || note.rfind("note: ", 0) == 0) << note;
    EXPECT_TRUE(note.find("a.obj: ") != std::string::npos ||
                note.find("b.obj: ") != std::string::npos)
        << "names no file: " << note;
    EXPECT_TRUE(seen.insert(note).second) << "said twice: " << note;
    EXPECT_EQ(note.find('\n'), std::string::npos) << note;
  }
}

TEST(KeyframesNotes, ClosedOutwardKeyframesNeedNoNote) {
  EXPECT_TRUE(notes_for(unit_box(), moved(unit_box(), Vec3(1, 0, 0))).empty());
}

TEST(KeyframesNotes, OpenSurfaceIsNotedOnceAndWarnedAboutWhenVolumeWasAsked) {
  TriangleMesh open = unit_box();
  open.triangles.resize(10);
  const std::vector<std::string> notes = notes_for(open, moved(open, Vec3(0, 1, 0)));
  expect_well_formed(notes);
  const std::string note = only_note_with(notes, "open surface");
  EXPECT_EQ(note,
            "note: a.obj: open surface (1 boundary loop): no volume term, no bending across "
            "boundary edges");
  const std::string warning =
      only_note_with(notes_for(open, moved(open, Vec3(0, 1, 0)), true), "open surface");
  EXPECT_EQ(warning.rfind("warning: a.obj: open surface", 0), 0u) << warning;
  EXPECT_NE(warning.find("--volume applies to closed components only"), std::string::npos);
}

TEST(KeyframesNotes, InwardOrientationIsANote) {
  const TriangleMesh inward = flipped(unit_box());
  const std::vector<std::string> notes = notes_for(inward, moved(inward, Vec3(0, 0, 1)));
  expect_well_formed(notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0].rfind("note: a.obj: closed surface is oriented inward", 0), 0u) << notes[0];
}

TEST(KeyframesNotes, ComponentsAreNotedWithTheirVolumeTerms) {
  TriangleMesh boxes = unit_box();
  for (const Vec3& p : unit_box().positions) boxes.positions.push_back(p + Vec3(3, 0, 0));
  for (const Triangle& t : unit_box().triangles)
    boxes.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
  boxes.triangles.resize(22);  // the second box open
  const std::vector<std::string> notes = notes_for(boxes, boxes);
  expect_well_formed(notes);
  EXPECT_EQ(only_note_with(notes, "connected components"),
            "note: a.obj: 2 connected components (1 closed): one volume term per closed "
            "component");
  EXPECT_NE(only_note_with(notes, "open component").find("1 open component of 2"),
            std::string::npos);
}

TEST(KeyframesNotes, UnreferencedVerticesAreAWarningWithCountAndFirst) {
  TriangleMesh box = unit_box();
  box.positions.push_back(Vec3(5, 5, 5));
  box.positions.push_back(Vec3(6, 5, 5));
  const std::vector<std::string> notes = notes_for(box, moved(box, Vec3(1, 0, 0)));
  expect_well_formed(notes);
  const std::string warning = only_note_with(notes, "on no face");
  EXPECT_EQ(warning.rfind("warning: a.obj: 2 vertices are on no face (first: vertex 8)", 0), 0u)
      << warning;
  EXPECT_NE(warning.find("carried through to the output"), std::string::npos);
}

TEST(KeyframesNotes, SelfIntersectingKeyframeIsAWarningNamingTheFile) {
  TriangleMesh boxes = unit_box();
  for (const Vec3& p : unit_box().positions) boxes.positions.push_back(p + Vec3(3, 0, 0));
  for (const Triangle& t : unit_box().triangles)
    boxes.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
  TriangleMesh crossing = boxes;
  for (int v = 8; v < 16; ++v) crossing.positions[v] -= Vec3(2.5, -0.2, -0.2);
  const std::vector<std::string> notes = notes_for(boxes, crossing);
  expect_well_formed(notes);
  const std::string warning = only_note_with(notes, "intersects itself");
  EXPECT_EQ(warning.rfind("warning: b.obj: surface intersects itself (", 0), 0u) << warning;
  EXPECT_NE(warning.find("first faces "), std::string::npos);
}

TEST(KeyframesNotes, VolumeChangingSignIsAWarning) {
  // The target mirrored: same faces, so its winding turns inward.
  TriangleMesh mirrored = unit_box();
  for (Vec3& p : mirrored.positions) p.x() = -p.x();
  const std::vector<std::string> notes = notes_for(unit_box(), mirrored);
  expect_well_formed(notes);
  const std::string warning = only_note_with(notes, "inside out");
  EXPECT_EQ(warning.rfind("warning: b.obj: closed component 0 is inside out relative to a.obj", 0),
            0u)
      << warning;
}

// With threads the two keyframes are inspected side by side: the same notes
// in the same order, both files' findings included.
TEST(KeyframesNotes, TheSameNotesOnTwoThreads) {
  TriangleMesh boxes = unit_box();
  for (const Vec3& p : unit_box().positions) boxes.positions.push_back(p + Vec3(3, 0, 0));
  for (const Triangle& t : unit_box().triangles)
    boxes.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
  boxes.positions.push_back(Vec3(9, 9, 9));  // on no face
  TriangleMesh crossing = boxes;
  for (int v = 8; v < 16; ++v) crossing.positions[v] -= Vec3(2.5, -0.2, -0.2);
  const MeshFile a = make_mesh_file("a.obj", boxes), b = make_mesh_file("b.obj", crossing);
  const std::vector<std::string> one = keyframe_notes(a, b, true, 1);
  EXPECT_EQ(keyframe_notes(a, b, true, 2), one);
  EXPECT_EQ(keyframe_notes(b, a, true, 3), keyframe_notes(b, a, true, 1));
  only_note_with(one, "intersects itself");
  only_note_with(one, "components");
}

TEST(LoadHandles, MapsFileVerticesOntoTheWeldedMesh) {
  // The box with vertex 0 written twice (file vertex 8 is a copy used by one
  // triangle): welded, they are one point.
  const std::string obj = write_temp_file(
      "handles_box.obj",
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\nv 0 0 0\n"
      "f 9 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\n"
      "f 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n");
  const MeshFile mesh = load_keyframe(obj);
  ASSERT_EQ(mesh.mesh.vertex_count(), 8);
  const std::string same = write_temp_file("same.txt", "8 0 0 -1\n0 0 0 -1\n7 2 2 2\n");
  const std::vector<Handle> handles = load_handles(same, mesh);
  ASSERT_EQ(handles.size(), 2u);
  EXPECT_EQ(handles[0].vertex, mesh.welded_index[0]);
  EXPECT_EQ(handles[0].position, Vec3(0, 0, -1));
  EXPECT_EQ(handles[1].vertex, mesh.welded_index[7]);
  const std::string differ = write_temp_file("differ.txt", "0 0 0 -1\n8 0 0 1\n");
  expect_error_containing<InputError>([&] { load_handles(differ, mesh); },
                                      {"differ.txt", "vertices 0 and 8", "different positions"});
}

}  // namespace
}  // namespace shellmorph
