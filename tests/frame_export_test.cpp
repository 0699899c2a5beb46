#include "frame_export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "errors.h"
#include "mesh_io.h"
#include "source_asset.h"
#include "test_meshes.h"

namespace shellmorph {
namespace {

using Frames = std::vector<std::vector<Vec3>>;

// A unit square whose UVs are cut along the diagonal (vertices 0 and 2 have
// two UVs each) and whose `v` numbering the frames must keep.
const std::string kCutSquare =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\nvt 0.25 0.75\nvt 0 1\n"
    "f 1/1 2/2 3/3\nf 1/4 3/5 4/6\n";

//! Frame k lifts the square's x = 1 side by 0.1 k and moves it by 1/3 in x.
Frames lifting(const MeshFile& file, int frames) {
  Frames result(frames, file.mesh.positions);
  for (int k = 0; k < frames; ++k) {
    for (Vec3& p : result[k]) {
      if (p.x() == 1) p += Vec3(k / 3.0, 0, 0.1 * k);
    }
  }
  return result;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

std::vector<std::string> lines_starting(const std::string& text, const std::string& tag) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    if (line.rfind(tag, 0) == 0) lines.push_back(line);
  }
  return lines;
}

//! A fresh directory under temp_dir().
std::string fresh_dir(const std::string& name) {
  const std::string dir = temp_dir() + "/" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(FrameExport, OneObjPerFrameInTheFileLayoutWithSeamsKept) {
  const MeshFile source = read_mesh(write_temp_file("square.obj", kCutSquare));
  const Frames frames = lifting(source, 3);
  const std::string dir = fresh_dir("obj_frames/nested");
  const std::vector<std::string> paths = write_frame_meshes(dir, source, frames, FrameFormat::kObj);
  EXPECT_EQ(paths, (std::vector<std::string>{dir + "/frame_0000.obj", dir + "/frame_0001.obj",
                                             dir + "/frame_0002.obj"}));
  const std::string text = read_all(paths[1]);
  EXPECT_EQ(text.rfind("# shellmorph " SHELLMORPH_VERSION " frame 1 of 2 (t = 0.5), vertices of " +
                           source.path + "\n",
                       0),
            0u)
      << text;
  // `v` lines in file order, shortest round-trip numbers.
  EXPECT_EQ(lines_starting(text, "v "),
            (std::vector<std::string>{"v 0 0 0", "v 1.3333333333333333 0 0.1",
                                      "v 1.3333333333333333 1 0.1", "v 0 1 0"}));
  // One vt and vn per output vertex; faces refer to the file's v.
  EXPECT_EQ(lines_starting(text, "vt ").size(), 6u);
  EXPECT_EQ(lines_starting(text, "vt ")[1], "vt 0.5 0.5");
  EXPECT_EQ(lines_starting(text, "vn ").size(), 6u);
  EXPECT_EQ(lines_starting(text, "f "),
            (std::vector<std::string>{"f 1/1/1 2/3/3 3/4/4", "f 1/2/2 3/5/5 4/6/6"}));
}

TEST(FrameExport, AnObjFrameReadsBackAsTheFrameWithTheSameLayout) {
  const MeshFile source = read_mesh(write_temp_file("square_back.obj", kCutSquare));
  const Frames frames = lifting(source, 2);
  const std::vector<std::string> paths =
      write_frame_meshes(fresh_dir("obj_back"), source, frames, FrameFormat::kObj);
  const MeshFile back = read_mesh(paths[1]);
  ASSERT_EQ(back.file_positions.size(), 4u);
  for (size_t v = 0; v < 4; ++v) {
    // OpenMesh reads coordinates as floats.
    EXPECT_EQ(back.file_positions[v],
              frames[1][source.welded_index[v]].cast<float>().cast<double>());
  }
  EXPECT_EQ(back.file_triangles, source.file_triangles);
  ASSERT_NE(back.asset, nullptr);
  EXPECT_EQ(back.asset->file_vertex, source.asset->file_vertex);
  EXPECT_EQ(back.asset->attributes.at("TEXCOORD_0").values,
            source.asset->attributes.at("TEXCOORD_0").values);
  EXPECT_EQ(back.asset->attributes.count("NORMAL"), 1u);
}

TEST(FrameExport, PlyHoldsPositionsAndTrianglesOnly) {
  const MeshFile source = make_mesh_file("box.obj", unit_box());
  Frames frames(2, source.mesh.positions);
  for (Vec3& p : frames[1]) p *= 0.1;
  const std::vector<std::string> paths =
      write_frame_meshes(fresh_dir("ply_frames"), source, frames, FrameFormat::kPly);
  const std::string text = read_all(paths[1]);
  EXPECT_EQ(text.rfind("ply\nformat ascii 1.0\ncomment shellmorph ", 0), 0u) << text;
  EXPECT_NE(text.find("\nelement vertex 8\nproperty double x\nproperty double y\nproperty double "
                      "z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n"
                      "0 0 0\n0.1 0 0\n"),
            std::string::npos)
      << text;
  const MeshFile back = read_mesh(paths[1]);
  EXPECT_EQ(back.file_triangles, source.file_triangles);
  EXPECT_EQ(back.file_positions[7], Vec3(0.1f, 0.1f, 0.1f));
}

TEST(FrameExport, SameFramesSameBytes) {
  const MeshFile source = read_mesh(write_temp_file("square_again.obj", kCutSquare));
  const Frames frames = lifting(source, 2);
  const std::string first =
      write_frame_meshes(fresh_dir("again_a"), source, frames, FrameFormat::kObj)[1];
  const std::string second =
      write_frame_meshes(fresh_dir("again_b"), source, frames, FrameFormat::kObj)[1];
  EXPECT_TRUE(read_all(first) == read_all(second));
}

TEST(FrameExport, RefusesBadFramesBeforeWritingAndAnUnusableDirectory) {
  const MeshFile source = make_mesh_file("box.obj", unit_box());
  Frames frames(2, source.mesh.positions);
  frames[1].pop_back();
  const std::string dir = fresh_dir("refused");
  expect_error_containing<OutputError>(
      [&] { write_frame_meshes(dir, source, frames, FrameFormat::kObj); },
      {dir + ": frame 1 has 7 vertices (expected 8, as the welded mesh of box.obj)"});
  EXPECT_FALSE(std::filesystem::exists(dir));
  const std::string file = write_temp_file("not_a_dir", "x");
  expect_error_containing<OutputError>(
      [&] {
        write_frame_meshes(file, source, Frames(2, source.mesh.positions), FrameFormat::kPly);
      },
      {file + ": cannot create the frames directory ("});
}

TEST(FrameExport, FormatNames) {
  EXPECT_EQ(parse_frame_format("OBJ"), FrameFormat::kObj);
  EXPECT_EQ(parse_frame_format("ply"), FrameFormat::kPly);
  expect_error_containing<UsageError>(
      [] { parse_frame_format("stl"); },
      {"--frames-format: 'stl' is not a format (expected obj or ply)"});
  EXPECT_EQ(frame_path("out", 12, FrameFormat::kPly), "out/frame_0012.ply");
}

}  // namespace
}  // namespace shellmorph
