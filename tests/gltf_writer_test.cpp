#include "gltf_writer.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "errors.h"
#include "gltf_accessor.h"
#include "gltf_validator.h"
#include "mesh_io.h"
#include "output_files.h"
#include "scratch_dir.h"
#include "source_asset.h"
#include "test_meshes.h"
#include "textured_gltf.h"

namespace shellmorph {
namespace {

using Frames = std::vector<std::vector<Vec3>>;

// ---------------------------------------------------------------------------
// Tiny procedural meshes.

//! The corner of the unit cube with bits (x, y, z) of `i`.
Vec3 cube_corner(int i) { return Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1); }

//! The six faces of the unit cube: four corner numbers each, and the outward
//! normal.
struct CubeFace {
  std::array<int, 4> corners;  //!< around the face, either orientation
  Vec3 outward;
};
std::vector<CubeFace> cube_faces() {
  std::vector<CubeFace> faces;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int a = 1 << ((axis + 1) % 3), b = 1 << ((axis + 2) % 3), s = side << axis;
      Vec3 outward = Vec3::Zero();
      outward[axis] = side ? 1 : -1;
      faces.push_back({{s, s | a, s | a | b, s | b}, outward});
    }
  }
  return faces;
}

//! Two triangles of quad (p, q, r, s), counter-clockwise seen from `outward`.
void add_quad(const std::vector<Vec3>& positions, const std::array<int, 4>& quad,
              const Vec3& outward, std::vector<Triangle>& triangles) {
  Triangle first{quad[0], quad[1], quad[2]}, second{quad[0], quad[2], quad[3]};
  const Vec3 normal =
      (positions[quad[1]] - positions[quad[0]]).cross(positions[quad[2]] - positions[quad[0]]);
  if (normal.dot(outward) < 0) {
    std::swap(first[1], first[2]);
    std::swap(second[1], second[2]);
  }
  triangles.push_back(first);
  triangles.push_back(second);
}

//! The welded mesh of the unit cube: 8 vertices, 12 outward triangles.
TriangleMesh welded_box() {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) mesh.positions.push_back(cube_corner(i));
  for (const CubeFace& face : cube_faces()) {
    add_quad(mesh.positions, face.corners, face.outward, mesh.triangles);
  }
  return mesh;
}

MeshFile box_file() {
  MeshFile file;
  file.path = "box.obj";
  file.mesh = welded_box();
  file.file_positions = file.mesh.positions;
  file.file_triangles = file.mesh.triangles;
  for (int v = 0; v < 8; ++v) file.welded_index.push_back(v);
  for (int t = 0; t < 12; ++t) file.source_face.push_back(t);
  return file;
}

//! The box with hard edges: each face has its own 4 vertices (24 in all),
//! welded to the 8 corners.
MeshFile split_box_file() {
  MeshFile file;
  file.path = "data/split box.obj";
  file.mesh = welded_box();
  for (const CubeFace& face : cube_faces()) {
    const int first = static_cast<int>(file.file_positions.size());
    for (const int corner : face.corners) {
      file.file_positions.push_back(cube_corner(corner));
      file.welded_index.push_back(corner);
    }
    add_quad(file.file_positions, {first, first + 1, first + 2, first + 3}, face.outward,
             file.file_triangles);
  }
  for (int t = 0; t < 12; ++t) file.source_face.push_back(t);
  return file;
}

//! The affine map of frame k of n: a growing rotation about z, non-uniform
//! scaling and translation; frame 0 is the identity.
Eigen::Affine3d frame_transform(int k, int n) {
  const double t = static_cast<double>(k) / (n - 1);
  return Eigen::Translation3d(0.1 * t, -0.2 * t, 0.3 * t) *
         Eigen::AngleAxisd(0.8 * t, Vec3::UnitZ()) *
         Eigen::Scaling(1.0 + 0.5 * t, 1.0, 1.0 - 0.25 * t);
}

Frames affine_frames(const TriangleMesh& mesh, int n) {
  Frames frames(n);
  for (int k = 0; k < n; ++k) {
    for (const Vec3& p : mesh.positions) frames[k].push_back(frame_transform(k, n) * p);
  }
  return frames;
}

// ---------------------------------------------------------------------------
// Files and reading back.

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

tinygltf::Model load(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string error, warning;
  const bool loaded = ends_with(path, ".glb")
                          ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                          : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  EXPECT_TRUE(loaded) << path << ": " << error;
  EXPECT_EQ(warning, "") << path;
  return model;
}

//! The bytes of a tightly packed accessor.
const unsigned char* accessor_bytes(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& accessor = model.accessors.at(index);
  const tinygltf::BufferView& view = model.bufferViews.at(accessor.bufferView);
  EXPECT_EQ(view.byteStride, 0u);
  return model.buffers.at(view.buffer).data.data() + view.byteOffset + accessor.byteOffset;
}

//! Every float of the accessor, dense or sparse.
std::vector<float> floats_of(const tinygltf::Model& model, int index) {
  EXPECT_EQ(model.accessors.at(index).componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const std::vector<double> decoded = decode_accessor(model, index, "test");
  return std::vector<float>(decoded.begin(), decoded.end());
}

std::vector<Eigen::Vector3f> vec3s_of(const tinygltf::Model& model, int index) {
  EXPECT_EQ(model.accessors.at(index).type, TINYGLTF_TYPE_VEC3);
  const std::vector<float> values = floats_of(model, index);
  std::vector<Eigen::Vector3f> vectors;
  for (size_t i = 0; i + 2 < values.size(); i += 3) {
    vectors.emplace_back(values[i], values[i + 1], values[i + 2]);
  }
  return vectors;
}

std::vector<std::uint32_t> indices_of(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& accessor = model.accessors.at(index);
  std::vector<std::uint32_t> indices(accessor.count);
  const unsigned char* bytes = accessor_bytes(model, index);
  for (size_t i = 0; i < accessor.count; ++i) {
    if (accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      std::uint16_t value;
      std::memcpy(&value, bytes + 2 * i, 2);
      indices[i] = value;
    } else {
      std::memcpy(&indices[i], bytes + 4 * i, 4);
    }
  }
  return indices;
}

const tinygltf::Primitive& the_primitive(const tinygltf::Model& model) {
  return model.meshes.at(0).primitives.at(0);
}

struct Case {
  std::string name;
  MeshFile source;
};
std::vector<Case> both_boxes() {
  return {{"welded box", box_file()}, {"split box", split_box_file()}};
}

constexpr int kFrames = 5;
constexpr double kFps = 12.0;

GltfAnimationOptions options_at(double fps) {
  GltfAnimationOptions options;
  options.fps = fps;
  return options;
}

// ---------------------------------------------------------------------------
// Layout.

TEST(GltfWriter, WritesOneTrianglePrimitiveWithOneTargetPerFrameAfterTheFirst) {
  ScratchDir dir;
  const MeshFile source = box_file();
  write_gltf_animation(dir / "box.glb", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  const tinygltf::Model model = load(dir / "box.glb");

  EXPECT_EQ(model.asset.version, "2.0");
  EXPECT_EQ(model.asset.generator, "shellmorph " SHELLMORPH_VERSION);
  ASSERT_EQ(model.scenes.size(), 1u);
  EXPECT_EQ(model.defaultScene, 0);
  EXPECT_EQ(model.scenes[0].nodes, std::vector<int>{0});
  ASSERT_EQ(model.nodes.size(), 1u);
  EXPECT_EQ(model.nodes[0].mesh, 0);
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);

  const tinygltf::Primitive& primitive = the_primitive(model);
  EXPECT_EQ(primitive.mode, TINYGLTF_MODE_TRIANGLES);
  EXPECT_EQ(primitive.attributes.size(), 2u);
  EXPECT_EQ(model.accessors.at(primitive.indices).componentType,
            TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  ASSERT_EQ(primitive.targets.size(), static_cast<size_t>(kFrames - 1));
  for (const auto& target : primitive.targets) {
    EXPECT_EQ(target.size(), 2u);
    EXPECT_EQ(target.count("POSITION"), 1u);
    EXPECT_EQ(target.count("NORMAL"), 1u);
  }

  EXPECT_EQ(model.meshes[0].weights, std::vector<double>(kFrames - 1, 0.0));
  const tinygltf::Value& names = model.meshes[0].extras.Get("targetNames");
  ASSERT_TRUE(names.IsArray());
  ASSERT_EQ(names.ArrayLen(), static_cast<size_t>(kFrames - 1));
  EXPECT_EQ(names.Get(0).Get<std::string>(), "frame_0001");
  EXPECT_EQ(names.Get(kFrames - 2).Get<std::string>(), "frame_0004");
}

TEST(GltfWriter, TheBaseIsTheSourceInItsFileLayout) {
  ScratchDir dir;
  const MeshFile source = split_box_file();
  write_gltf_animation(dir / "box.glb", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  const tinygltf::Model model = load(dir / "box.glb");
  const tinygltf::Primitive& primitive = the_primitive(model);

  const auto positions = vec3s_of(model, primitive.attributes.at("POSITION"));
  ASSERT_EQ(positions.size(), source.file_positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    EXPECT_EQ(positions[v], source.file_positions[v].cast<float>()) << "vertex " << v;
  }
  const auto indices = indices_of(model, primitive.indices);
  ASSERT_EQ(indices.size(), 3 * source.file_triangles.size());
  for (size_t t = 0; t < source.file_triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(indices[3 * t + c], static_cast<std::uint32_t>(source.file_triangles[t][c]));
    }
  }
}

TEST(GltfWriter, FloatAccessorBoundsAreExactAndPresentWhereRequired) {
  ScratchDir dir;
  const MeshFile source = split_box_file();
  write_gltf_animation(dir / "box.gltf", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  const tinygltf::Model model = load(dir / "box.gltf");
  const tinygltf::Primitive& primitive = the_primitive(model);

  std::vector<int> required = {primitive.attributes.at("POSITION"),
                               model.animations.at(0).samplers.at(0).input};
  for (const auto& target : primitive.targets) required.push_back(target.at("POSITION"));
  for (const int index : required) {
    const tinygltf::Accessor& accessor = model.accessors[index];
    EXPECT_FALSE(accessor.minValues.empty()) << "accessor " << index;
    EXPECT_FALSE(accessor.maxValues.empty()) << "accessor " << index;
  }
  for (size_t index = 0; index < model.accessors.size(); ++index) {
    const tinygltf::Accessor& accessor = model.accessors[index];
    if (accessor.minValues.empty() || accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
      continue;
    }
    const size_t components = component_count(accessor.type);
    ASSERT_EQ(accessor.minValues.size(), components);
    ASSERT_EQ(accessor.maxValues.size(), components);
    std::vector<double> low(components, INFINITY), high(components, -INFINITY);
    const std::vector<float> values = floats_of(model, static_cast<int>(index));
    for (size_t i = 0; i < values.size(); ++i) {
      low[i % components] = std::min(low[i % components], double(values[i]));
      high[i % components] = std::max(high[i % components], double(values[i]));
    }
    // Exact: the JSON numbers read back as the very floats in the buffer.
    EXPECT_EQ(accessor.minValues, low) << "accessor " << index;
    EXPECT_EQ(accessor.maxValues, high) << "accessor " << index;
  }
}

TEST(GltfWriter, TheAnimationShowsExactlyOneTargetPerFrame) {
  ScratchDir dir;
  const MeshFile source = box_file();
  write_gltf_animation(dir / "box.glb", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  const tinygltf::Model model = load(dir / "box.glb");

  ASSERT_EQ(model.animations.size(), 1u);
  const tinygltf::Animation& animation = model.animations[0];
  EXPECT_EQ(animation.name, "interpolation");
  ASSERT_EQ(animation.channels.size(), 1u);
  EXPECT_EQ(animation.channels[0].target_node, 0);
  EXPECT_EQ(animation.channels[0].target_path, "weights");
  ASSERT_EQ(animation.samplers.size(), 1u);
  const tinygltf::AnimationSampler& sampler = animation.samplers[0];
  EXPECT_EQ(sampler.interpolation, "LINEAR");

  const std::vector<float> times = floats_of(model, sampler.input);
  ASSERT_EQ(times.size(), static_cast<size_t>(kFrames));
  for (int k = 0; k < kFrames; ++k) EXPECT_EQ(times[k], static_cast<float>(k / kFps));

  const int targets = kFrames - 1;
  const std::vector<float> weights = floats_of(model, sampler.output);
  ASSERT_EQ(weights.size(), static_cast<size_t>(kFrames * targets));
  for (int k = 0; k < kFrames; ++k) {
    for (int j = 0; j < targets; ++j) {
      EXPECT_EQ(weights[k * targets + j], j == k - 1 ? 1.0f : 0.0f) << "frame " << k;
    }
  }
  // Animation data is not bound to the GPU; vertex and index data are.
  EXPECT_EQ(model.bufferViews.at(model.accessors[sampler.input].bufferView).target, 0);
  EXPECT_EQ(model.bufferViews.at(model.accessors[sampler.output].bufferView).target, 0);
  const tinygltf::Primitive& primitive = the_primitive(model);
  EXPECT_EQ(model.bufferViews.at(model.accessors[primitive.indices].bufferView).target,
            TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  EXPECT_EQ(
      model.bufferViews.at(model.accessors[primitive.attributes.at("POSITION")].bufferView).target,
      TINYGLTF_TARGET_ARRAY_BUFFER);
}

TEST(GltfWriter, BufferViewsAreAlignedToFourBytes) {
  ScratchDir dir;
  MeshFile source = box_file();
  source.file_triangles.pop_back();  // 11 triangles: 33 shorts, an odd length
  write_gltf_animation(dir / "box.glb", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  const tinygltf::Model model = load(dir / "box.glb");
  for (const tinygltf::BufferView& view : model.bufferViews) EXPECT_EQ(view.byteOffset % 4, 0u);
  EXPECT_TRUE(passes_gltf_validator(dir / "box.glb"));
}

// ---------------------------------------------------------------------------
// Geometry.

TEST(GltfWriter, BasePlusDeltaReproducesEveryFrame) {
  for (const std::string extension : {".glb", ".gltf"}) {
    for (const Case& box : both_boxes()) {
      SCOPED_TRACE(box.name + extension);
      ScratchDir dir;
      const Frames frames = affine_frames(box.source.mesh, kFrames);
      write_gltf_animation(dir / ("box" + extension), box.source, frames, options_at(kFps));
      const tinygltf::Model model = load(dir / ("box" + extension));
      const tinygltf::Primitive& primitive = the_primitive(model);
      const auto base = vec3s_of(model, primitive.attributes.at("POSITION"));
      for (int k = 1; k < kFrames; ++k) {
        const auto delta = vec3s_of(model, primitive.targets.at(k - 1).at("POSITION"));
        ASSERT_EQ(delta.size(), base.size());
        for (size_t v = 0; v < base.size(); ++v) {
          const Vec3 expected = frames[k][box.source.welded_index[v]];
          EXPECT_LT(((base[v] + delta[v]).cast<double>() - expected).norm(), 1e-6)
              << "frame " << k << " vertex " << v;
        }
      }
    }
  }
}

TEST(GltfWriter, SplitVerticesKeepTheNormalOfTheirOwnFace) {
  ScratchDir dir;
  const MeshFile source = split_box_file();
  write_gltf_animation(dir / "box.glb", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  const tinygltf::Model model = load(dir / "box.glb");
  const tinygltf::Primitive& primitive = the_primitive(model);
  const auto base = vec3s_of(model, primitive.attributes.at("NORMAL"));
  const std::vector<CubeFace> faces = cube_faces();
  ASSERT_EQ(base.size(), 4 * faces.size());

  for (size_t v = 0; v < base.size(); ++v) {
    EXPECT_EQ(base[v], faces[v / 4].outward.cast<float>()) << "vertex " << v;
  }
  // The three copies of a corner face three different ways.
  for (int corner = 0; corner < 8; ++corner) {
    std::vector<Eigen::Vector3f> copies;
    for (size_t v = 0; v < base.size(); ++v) {
      if (source.welded_index[v] == corner) copies.push_back(base[v]);
    }
    ASSERT_EQ(copies.size(), 3u);
    EXPECT_FLOAT_EQ(copies[0].dot(copies[1]), 0.0f);
    EXPECT_FLOAT_EQ(copies[0].dot(copies[2]), 0.0f);
    EXPECT_FLOAT_EQ(copies[1].dot(copies[2]), 0.0f);
  }
  // In frame k, an affine map moves face normals by its inverse transpose.
  for (int k = 1; k < kFrames; ++k) {
    const Eigen::Matrix3d normal_map = frame_transform(k, kFrames).linear().inverse().transpose();
    const auto delta = vec3s_of(model, primitive.targets.at(k - 1).at("NORMAL"));
    for (size_t v = 0; v < base.size(); ++v) {
      const Vec3 expected = (normal_map * faces[v / 4].outward).normalized();
      EXPECT_LT(((base[v] + delta[v]).cast<double>() - expected).norm(), 1e-6)
          << "frame " << k << " vertex " << v;
    }
  }
}

TEST(GltfWriter, WeldedVerticesGetUnitOutwardNormals) {
  ScratchDir dir;
  const MeshFile source = box_file();
  write_gltf_animation(dir / "box.glb", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  const tinygltf::Model model = load(dir / "box.glb");
  const auto normals = vec3s_of(model, the_primitive(model).attributes.at("NORMAL"));
  const Vec3 center(0.5, 0.5, 0.5);
  for (size_t v = 0; v < normals.size(); ++v) {
    EXPECT_NEAR(normals[v].norm(), 1.0f, 1e-6f) << "vertex " << v;
    // Outward, and strictly inside the corner's octant.
    const Vec3 outward = source.file_positions[v] - center;
    for (int axis = 0; axis < 3; ++axis) EXPECT_GT(normals[v][axis] * outward[axis], 0.0);
  }
}

TEST(GltfWriter, AVertexWithoutTrianglesGetsAUnitNormalAndNoNaN) {
  ScratchDir dir;
  MeshFile source = box_file();
  source.mesh.positions.push_back(Vec3(2, 2, 2));  // isolated in both layouts
  source.file_positions.push_back(Vec3(2, 2, 2));
  source.welded_index.push_back(8);
  write_gltf_animation(dir / "box.glb", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  const tinygltf::Model model = load(dir / "box.glb");
  const tinygltf::Primitive& primitive = the_primitive(model);
  EXPECT_EQ(vec3s_of(model, primitive.attributes.at("NORMAL"))[8], Eigen::Vector3f(0, 0, 1));
  for (const auto& target : primitive.targets) {
    EXPECT_EQ(vec3s_of(model, target.at("NORMAL"))[8], Eigen::Vector3f(0, 0, 0));
  }
  EXPECT_TRUE(passes_gltf_validator(dir / "box.glb"));
}

// ---------------------------------------------------------------------------
// Files.

TEST(GltfWriter, WrittenFilesPassTheGltfValidator) {
  for (const std::string extension : {".glb", ".gltf"}) {
    for (const Case& box : both_boxes()) {
      SCOPED_TRACE(box.name + extension);
      ScratchDir dir;
      write_gltf_animation(dir / ("box" + extension), box.source,
                           affine_frames(box.source.mesh, kFrames), options_at(kFps));
      EXPECT_TRUE(passes_gltf_validator(dir / ("box" + extension)));
    }
  }
}

TEST(GltfWriter, GltfIsOneFileWithAnEmbeddedBuffer) {
  ScratchDir dir;
  const MeshFile source = box_file();
  write_gltf_animation(dir / "box.gltf", source, affine_frames(source.mesh, kFrames),
                       options_at(kFps));
  EXPECT_EQ(dir.files(), std::vector<std::string>{"box.gltf"});
  const std::string json = read_all(dir / "box.gltf");
  EXPECT_NE(json.find("\"uri\": \"data:application/octet-stream;base64,"), std::string::npos);
  EXPECT_EQ(load(dir / "box.gltf").buffers.size(), 1u);
}

TEST(GltfWriter, WritingTwiceGivesIdenticalBytes) {
  for (const std::string extension : {".glb", ".gltf"}) {
    SCOPED_TRACE(extension);
    ScratchDir dir;
    const MeshFile source = split_box_file();
    const Frames frames = affine_frames(source.mesh, kFrames);
    write_gltf_animation(dir / ("first" + extension), source, frames, options_at(kFps));
    write_gltf_animation(dir / ("second" + extension), source, frames, options_at(kFps));
    const std::string first = read_all(dir / ("first" + extension));
    EXPECT_FALSE(first.empty());
    EXPECT_TRUE(first == read_all(dir / ("second" + extension)));
  }
}

TEST(GltfWriter, UsesUnsignedIntIndicesWhenUnsignedShortDoesNotFit) {
  // A 257 x 256 grid: 65792 vertices, beyond UNSIGNED_SHORT (65535 is reserved).
  const int columns = 257, rows = 256;
  MeshFile source;
  source.path = "grid.obj";
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i) source.mesh.positions.push_back(Vec3(i, j, 0));
  }
  for (int j = 0; j + 1 < rows; ++j) {
    for (int i = 0; i + 1 < columns; ++i) {
      const int a = j * columns + i, b = a + 1, c = a + columns, d = c + 1;
      source.mesh.triangles.push_back({a, b, d});
      source.mesh.triangles.push_back({a, d, c});
    }
  }
  source.file_positions = source.mesh.positions;
  source.file_triangles = source.mesh.triangles;
  for (int v = 0; v < source.mesh.vertex_count(); ++v) source.welded_index.push_back(v);

  ScratchDir dir;
  Frames frames(2, source.mesh.positions);
  for (Vec3& p : frames[1]) p.z() = 0.01 * p.x();
  write_gltf_animation(dir / "grid.glb", source, frames, options_at(kFps));
  const tinygltf::Model model = load(dir / "grid.glb");
  const tinygltf::Primitive& primitive = the_primitive(model);
  EXPECT_EQ(model.accessors.at(primitive.indices).componentType,
            TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  EXPECT_EQ(indices_of(model, primitive.indices).back(),
            static_cast<std::uint32_t>(source.file_triangles.back()[2]));
  EXPECT_TRUE(passes_gltf_validator(dir / "grid.glb"));
}

TEST(GltfWriter, Accepts256TargetsAndRefusesMore) {
  ScratchDir dir;
  const MeshFile source = box_file();
  write_gltf_animation(dir / "max.glb", source, affine_frames(source.mesh, 257), options_at(24.0));
  EXPECT_EQ(the_primitive(load(dir / "max.glb")).targets.size(), 256u);
  EXPECT_TRUE(passes_gltf_validator(dir / "max.glb"));

  try {
    write_gltf_animation(dir / "over.glb", source, affine_frames(source.mesh, 258),
                         options_at(24.0));
    FAIL() << "no exception";
  } catch (const OutputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(dir / "over.glb: ", 0), 0u) << message;
    EXPECT_NE(message.find("257 morph targets"), std::string::npos) << message;
    EXPECT_NE(message.find("at most 256"), std::string::npos) << message;
    EXPECT_NE(message.find("--frames must be at most 257"), std::string::npos) << message;
  }
  EXPECT_EQ(dir.files(), std::vector<std::string>{"max.glb"});
}

std::string target_name_for_test(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "frame_%04d", frame);
  return name;
}

// ---------------------------------------------------------------------------
// Refusals: each throws OutputError and writes nothing.

//! Runs `write` expecting an OutputError whose message is `expected` (or
//! contains it, when `exact` is false).
template <typename Write>
void expect_output_error(Write write, const std::string& expected, bool exact = true) {
  try {
    write();
    ADD_FAILURE() << "no exception; expected: " << expected;
  } catch (const OutputError& error) {
    if (exact) {
      EXPECT_EQ(std::string(error.what()), expected);
    } else {
      EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
    }
  }
}

TEST(GltfWriter, RefusesAnUnknownExtension) {
  ScratchDir dir;
  const MeshFile source = box_file();
  const Frames frames = affine_frames(source.mesh, kFrames);
  expect_output_error([&] { write_gltf_animation(dir / "box.obj", source, frames, {}); },
                      dir /
                          "box.obj: unknown output format (expected a file name ending in "
                          ".glb or .gltf)");
  EXPECT_TRUE(dir.files().empty());
}

TEST(GltfWriter, RefusesBadFrames) {
  ScratchDir dir;
  const std::string path = dir / "box.glb";
  const MeshFile source = box_file();
  expect_output_error(
      [&] { write_gltf_animation(path, source, affine_frames(source.mesh, 2), options_at(0)); },
      "expected a positive, finite number of frames per second", false);
  expect_output_error(
      [&] { write_gltf_animation(path, source, Frames(1, source.mesh.positions), {}); },
      path + ": 1 frame(s) to write (expected at least 2: the source and the target)");
  Frames short_frame = affine_frames(source.mesh, 3);
  short_frame[1].pop_back();
  expect_output_error(
      [&] { write_gltf_animation(path, source, short_frame, {}); },
      path + ": frame 1 has 7 vertices (expected 8, as the welded mesh of box.obj)");
  Frames huge = affine_frames(source.mesh, 3);
  huge[2][5].x() = 1e300;
  expect_output_error([&] { write_gltf_animation(path, source, huge, {}); },
                      "frame 2 vertex 5 exceeds the float range", false);
  EXPECT_TRUE(dir.files().empty());
}

TEST(GltfWriter, NonFiniteFrameIsRefusedAndTheExistingFileSurvives) {
  ScratchDir dir;
  const std::string path = dir / "box.gltf";
  const MeshFile source = box_file();
  Frames frames = affine_frames(source.mesh, kFrames);
  write_gltf_animation(path, source, frames, {});
  const std::string before = read_all(path);

  frames[2][3].y() = std::numeric_limits<double>::quiet_NaN();
  expect_output_error([&] { write_gltf_animation(path, source, frames, {}); },
                      path + ": frame 2 vertex 3 is not finite (expected finite coordinates)");
  frames[2][3].y() = std::numeric_limits<double>::infinity();
  expect_output_error([&] { write_gltf_animation(path, source, frames, {}); },
                      path + ": frame 2 vertex 3 is not finite (expected finite coordinates)");
  EXPECT_TRUE(read_all(path) == before);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"box.gltf"});
}

TEST(GltfWriter, UnwritablePathIsAnOutputErrorAndLeavesNothing) {
  ScratchDir dir;
  const MeshFile source = box_file();
  const Frames frames = affine_frames(source.mesh, kFrames);
  expect_output_error([&] { write_gltf_animation(dir / "missing/x.glb", source, frames, {}); },
                      dir / "missing/x.glb: cannot write (No such file or directory)");
  // Root ignores a read-only directory; a regular file as the directory stops everyone.
  std::ofstream(dir / "plain") << "a file";
  expect_output_error([&] { write_gltf_animation(dir / "plain/x.gltf", source, frames, {}); },
                      dir / "plain/x.gltf: cannot write (Not a directory)");
  EXPECT_EQ(dir.files(), std::vector<std::string>{"plain"});
}

// ---------------------------------------------------------------------------
// What a glTF source brings survives the round trip.

//! Every value of the accessor, decoded (normalized integers as floats).
std::vector<double> values_of(const tinygltf::Model& model, int index) {
  return decode_accessor(model, index, "test");
}

//! An affine animation of a keyframe file's welded mesh.
Frames affine_frames(const MeshFile& file, int n) { return affine_frames(file.mesh, n); }

struct RoundTrip {
  tinygltf::Model source;
  tinygltf::Model output;
  std::string output_path;
};

RoundTrip round_trip(const std::string& source_name, const std::string& output_name,
                     const TexturedBoxOptions& options, const ScratchDir& dir) {
  RoundTrip trip;
  const std::string source_path = write_textured_box(source_name, options);
  const MeshFile source = read_mesh(source_path);
  trip.output_path = dir / output_name;
  write_gltf_animation(trip.output_path, source, affine_frames(source, kFrames), options_at(kFps));
  trip.source = load(source_path);
  trip.output = load(trip.output_path);
  return trip;
}

TEST(GltfWriterSource, AttributesMaterialTexturesAndNodesSurvive) {
  for (const std::string source_name : {"textured.gltf", "textured.glb"}) {
    for (const std::string output_name : {"out.glb", "out.gltf"}) {
      SCOPED_TRACE(source_name + " -> " + output_name);
      ScratchDir dir;
      const RoundTrip trip = round_trip(source_name, output_name, {}, dir);
      const tinygltf::Primitive& in = trip.source.meshes.at(0).primitives.at(0);
      const tinygltf::Primitive& out = the_primitive(trip.output);

      std::vector<std::string> names;
      for (const auto& attribute : out.attributes) names.push_back(attribute.first);
      EXPECT_EQ(names, (std::vector<std::string>{"COLOR_0", "NORMAL", "POSITION", "TANGENT",
                                                 "TEXCOORD_0", "TEXCOORD_1"}));
      for (const std::string name : {"POSITION", "NORMAL", "TANGENT", "TEXCOORD_0", "TEXCOORD_1"}) {
        EXPECT_EQ(values_of(trip.output, out.attributes.at(name)),
                  values_of(trip.source, in.attributes.at(name)))
            << name;
      }
      // Normalized bytes come back as the floats they stand for.
      const std::vector<double> colors = values_of(trip.output, out.attributes.at("COLOR_0"));
      const std::vector<double> source_colors = values_of(trip.source, in.attributes.at("COLOR_0"));
      ASSERT_EQ(colors.size(), source_colors.size());
      for (size_t i = 0; i < colors.size(); ++i) {
        EXPECT_EQ(colors[i], static_cast<float>(source_colors[i])) << "component " << i;
      }

      EXPECT_EQ(out.material, 0);
      ASSERT_EQ(trip.output.materials.size(), 1u);
      EXPECT_TRUE(trip.output.materials[0] == trip.source.materials[0]);
      EXPECT_TRUE(trip.output.textures == trip.source.textures);
      EXPECT_TRUE(trip.output.samplers == trip.source.samplers);
      ASSERT_EQ(trip.output.images.size(), 1u);
      const tinygltf::Image& image = trip.output.images[0];
      EXPECT_EQ(image.name, "swatch");
      EXPECT_EQ(image.mimeType, "image/png");
      EXPECT_EQ(image.uri, "");
      ASSERT_GE(image.bufferView, 0);
      const tinygltf::BufferView& view = trip.output.bufferViews.at(image.bufferView);
      EXPECT_EQ(
          std::string(trip.output.buffers[0].data.begin() + view.byteOffset,
                      trip.output.buffers[0].data.begin() + view.byteOffset + view.byteLength),
          textured_box_png());
      // Only the extensions the kept objects use.
      EXPECT_EQ(trip.output.extensionsUsed, std::vector<std::string>{"KHR_texture_transform"});

      ASSERT_EQ(trip.output.nodes.size(), 2u);
      EXPECT_EQ(trip.output.nodes[0].name, "root");
      EXPECT_EQ(trip.output.nodes[0].translation, (std::vector<double>{1, 2, 3}));
      EXPECT_EQ(trip.output.nodes[0].children, std::vector<int>{1});
      EXPECT_EQ(trip.output.nodes[1].name, "box");
      EXPECT_EQ(trip.output.nodes[1].rotation, trip.source.nodes[1].rotation);
      EXPECT_EQ(trip.output.nodes[1].scale, (std::vector<double>{2, 2, 2}));
      EXPECT_EQ(trip.output.nodes[1].mesh, 0);
      EXPECT_EQ(trip.output.meshes[0].name, "box");
      EXPECT_EQ(trip.output.asset.copyright, "2026 Test Artist");
      EXPECT_EQ(trip.output.animations.at(0).channels.at(0).target_node, 1);
      EXPECT_TRUE(passes_gltf_validator(trip.output_path));
    }
  }
}

TEST(GltfWriterSource, ExternalImageIsEmbeddedAndMatrixNodeKept) {
  ScratchDir dir;
  TexturedBoxOptions options;
  options.external_image = true;
  options.matrix = true;
  const RoundTrip trip = round_trip("external.gltf", "out.glb", options, dir);
  ASSERT_EQ(trip.output.images.size(), 1u);
  ASSERT_GE(trip.output.images[0].bufferView, 0);
  EXPECT_EQ(trip.output.images[0].uri, "");
  EXPECT_EQ(trip.output.images[0].mimeType, "image/png");  // told by its signature
  EXPECT_EQ(trip.output.nodes.at(1).matrix, trip.source.nodes.at(1).matrix);
  EXPECT_TRUE(trip.output.nodes.at(1).rotation.empty());
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.glb"});  // one file, no image beside it
  EXPECT_TRUE(passes_gltf_validator(trip.output_path));
}

TEST(GltfWriterSource, HardEdgesStayHardAndTangentsFollowTheNormals) {
  ScratchDir dir;
  const RoundTrip trip = round_trip("hard.glb", "out.glb", {}, dir);
  const tinygltf::Primitive& out = the_primitive(trip.output);
  const auto base_normals = vec3s_of(trip.output, out.attributes.at("NORMAL"));
  const std::vector<double> tangents = values_of(trip.output, out.attributes.at("TANGENT"));
  for (int k = 1; k < kFrames; ++k) {
    const Eigen::Matrix3d normal_map = frame_transform(k, kFrames).linear().inverse().transpose();
    const auto normal_delta = vec3s_of(trip.output, out.targets.at(k - 1).at("NORMAL"));
    const auto tangent_delta = vec3s_of(trip.output, out.targets.at(k - 1).at("TANGENT"));
    for (size_t v = 0; v < base_normals.size(); ++v) {
      // Each of the 24 vertices keeps its own face's normal, moved by the frame.
      const Vec3 expected = (normal_map * base_normals[v].cast<double>()).normalized();
      const Vec3 normal = (base_normals[v] + normal_delta[v]).cast<double>();
      EXPECT_LT((normal - expected).norm(), 1e-6) << "frame " << k << " vertex " << v;
      const Vec3 tangent = Vec3(tangents[4 * v], tangents[4 * v + 1], tangents[4 * v + 2]) +
                           tangent_delta[v].cast<double>();
      EXPECT_NEAR(tangent.norm(), 1.0, 1e-6);
      EXPECT_NEAR(tangent.dot(normal), 0.0, 1e-6);
    }
  }
  EXPECT_TRUE(passes_gltf_validator(trip.output_path));
}

TEST(GltfWriterSource, AuthoredNormalsAreCarriedByTheMotion) {
  // Smooth normals on a welded box, pointing away from its center: not what
  // the area-weighted normals would be. A rotation must rotate them.
  MeshFile source = box_file();
  auto asset = std::make_shared<SourceAsset>();
  VertexAttribute normal{3, {}};
  for (const Vec3& p : source.file_positions) {
    const Vec3 n = (p - Vec3(0.5, 0.5, 0.5)).normalized();
    for (int axis = 0; axis < 3; ++axis) normal.values.push_back(static_cast<float>(n[axis]));
  }
  asset->attributes["NORMAL"] = normal;
  source.asset = asset;
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  Frames frames = {source.mesh.positions, {}};
  for (const Vec3& p : source.mesh.positions) frames[1].push_back(turn * p);

  ScratchDir dir;
  write_gltf_animation(dir / "smooth.glb", source, frames, options_at(kFps));
  const tinygltf::Model model = load(dir / "smooth.glb");
  const tinygltf::Primitive& primitive = the_primitive(model);
  const auto base = vec3s_of(model, primitive.attributes.at("NORMAL"));
  const auto delta = vec3s_of(model, primitive.targets.at(0).at("NORMAL"));
  for (size_t v = 0; v < base.size(); ++v) {
    EXPECT_EQ(base[v], Eigen::Map<const Eigen::Vector3f>(&normal.values[3 * v])) << "vertex " << v;
    const Vec3 expected = turn * base[v].cast<double>();
    EXPECT_LT(((base[v] + delta[v]).cast<double>() - expected).norm(), 1e-6) << "vertex " << v;
  }
  EXPECT_TRUE(passes_gltf_validator(dir / "smooth.glb"));
}

TEST(GltfWriterSource, ObjCornersWithDifferentUvsAreSplit) {
  // A unit square of two triangles whose UVs are cut along the diagonal:
  // vertices 0 and 2 (0-based) have two UVs each.
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\nvt 0.25 0.75\nvt 0 1\n"
      "f 1/1 2/2 3/3\nf 1/4 3/5 4/6\n";
  const MeshFile source = read_mesh(write_temp_file("cut.obj", obj));
  ASSERT_EQ(source.file_positions.size(), 4u);  // pins still count `v` lines
  ScratchDir dir;
  Frames frames = {source.mesh.positions, source.mesh.positions};
  for (Vec3& p : frames[1]) p.z() = 0.5 * p.x();
  write_gltf_animation(dir / "cut.gltf", source, frames, options_at(kFps));
  const tinygltf::Model model = load(dir / "cut.gltf");
  const tinygltf::Primitive& primitive = the_primitive(model);
  // Output vertices by file vertex, then by first use; v flipped to glTF's origin.
  EXPECT_EQ(values_of(model, primitive.attributes.at("TEXCOORD_0")),
            (std::vector<double>{0, 1, 0.5, 0.5, 1, 1, 1, 0, 0.25, 0.25, 0, 0}));
  EXPECT_EQ(values_of(model, primitive.indices), (std::vector<double>{0, 2, 3, 1, 4, 5}));
  const auto positions = vec3s_of(model, primitive.attributes.at("POSITION"));
  ASSERT_EQ(positions.size(), 6u);
  EXPECT_EQ(positions[0], positions[1]);  // vertex 0's two corners
  EXPECT_EQ(positions[3], positions[4]);  // vertex 2's
  // Both copies move together: the targets follow the file vertex.
  const auto delta = vec3s_of(model, primitive.targets.at(0).at("POSITION"));
  EXPECT_EQ(delta[3], delta[4]);
  EXPECT_TRUE(passes_gltf_validator(dir / "cut.gltf"));
}

// ---------------------------------------------------------------------------
// Sparse targets.

//! The box, whose x = 0 face (vertices 0, 2, 4, 6) does not move.
Frames pinned_frames(const MeshFile& source, int n) {
  Frames frames = affine_frames(source, n);
  for (Frames::value_type& frame : frames) {
    for (int v = 0; v < 8; v += 2) frame[v] = source.mesh.positions[v];
  }
  return frames;
}

TEST(GltfWriterSparse, PinnedVerticesMakeTargetsSparseWithExactValues) {
  ScratchDir dir;
  const MeshFile source = box_file();
  const Frames frames = pinned_frames(source, kFrames);
  write_gltf_animation(dir / "pinned.glb", source, frames, options_at(kFps));
  const tinygltf::Model model = load(dir / "pinned.glb");
  const tinygltf::Primitive& primitive = the_primitive(model);
  for (int k = 1; k < kFrames; ++k) {
    const int index = primitive.targets.at(k - 1).at("POSITION");
    const tinygltf::Accessor& accessor = model.accessors.at(index);
    ASSERT_TRUE(accessor.sparse.isSparse) << "frame " << k;
    EXPECT_EQ(accessor.bufferView, -1);
    EXPECT_EQ(accessor.sparse.count, 4);
    EXPECT_EQ(accessor.sparse.indices.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
    const auto delta = vec3s_of(model, index);
    for (int v = 0; v < 8; ++v) {
      const Vec3 expected = frames[k][v] - source.file_positions[v];
      EXPECT_LT((delta[v].cast<double>() - expected).norm(), 1e-7)
          << "frame " << k << " vertex " << v;
      if (v % 2 == 0) EXPECT_EQ(delta[v], Eigen::Vector3f::Zero());
    }
  }
  EXPECT_TRUE(passes_gltf_validator(dir / "pinned.glb"));
}

TEST(GltfWriterSparse, DenseWhenSparseWouldNotBeSmallerAndNoDataWhenNothingMoves) {
  ScratchDir dir;
  const MeshFile source = box_file();
  Frames frames = affine_frames(source, 3);
  frames[1] = source.mesh.positions;  // frame 1 is the base: all deltas zero
  write_gltf_animation(dir / "box.gltf", source, frames, options_at(kFps));
  const tinygltf::Model model = load(dir / "box.gltf");
  const tinygltf::Primitive& primitive = the_primitive(model);
  const tinygltf::Accessor& still = model.accessors.at(primitive.targets.at(0).at("POSITION"));
  EXPECT_EQ(still.bufferView, -1);
  EXPECT_FALSE(still.sparse.isSparse);
  EXPECT_EQ(still.minValues, (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(vec3s_of(model, primitive.targets.at(0).at("POSITION")),
            std::vector<Eigen::Vector3f>(8, Eigen::Vector3f::Zero()));
  const tinygltf::Accessor& moving = model.accessors.at(primitive.targets.at(1).at("POSITION"));
  EXPECT_FALSE(moving.sparse.isSparse);  // vertex 0 stays, but 7 of 8 move
  EXPECT_GE(moving.bufferView, 0);
  EXPECT_TRUE(passes_gltf_validator(dir / "box.gltf"));
}

// ---------------------------------------------------------------------------
// Deterministic bytes.

TEST(GltfWriterDeterminism, GlbHoldsTheGltfJsonWithoutTheBufferUri) {
  ScratchDir dir;
  const MeshFile source = read_mesh(write_textured_box("determinism.gltf"));
  const Frames frames = affine_frames(source, kFrames);
  write_gltf_animation(dir / "a.glb", source, frames, options_at(kFps));
  write_gltf_animation(dir / "a.gltf", source, frames, options_at(kFps));
  const std::string gltf = without_buffer_uri(read_all(dir / "a.gltf"));
  ASSERT_NE(gltf, "");
  EXPECT_TRUE(glb_json(read_all(dir / "a.glb")) == gltf) << "the JSON parts differ";
  // Nothing that is not a number in JSON.
  for (const std::string bad : {"nan", "inf", "null"}) {
    EXPECT_EQ(gltf.find(bad), std::string::npos) << bad;
  }
  EXPECT_TRUE(passes_gltf_validator(dir / "a.glb"));
  EXPECT_TRUE(passes_gltf_validator(dir / "a.gltf"));
}

TEST(GltfWriterDeterminism, SameInputsSameBytesWithEverySourceFeature) {
  for (const std::string extension : {".glb", ".gltf"}) {
    SCOPED_TRACE(extension);
    ScratchDir dir;
    const std::string source_path = write_textured_box("again.gltf");
    const MeshFile first_read = read_mesh(source_path);
    const MeshFile second_read = read_mesh(source_path);
    write_gltf_animation(dir / ("first" + extension), first_read,
                         pinned_frames(first_read, kFrames), options_at(kFps));
    write_gltf_animation(dir / ("second" + extension), second_read,
                         pinned_frames(second_read, kFrames), options_at(kFps));
    EXPECT_TRUE(read_all(dir / ("first" + extension)) == read_all(dir / ("second" + extension)));
    EXPECT_TRUE(passes_gltf_validator(dir / ("first" + extension)));
  }
}

// ---------------------------------------------------------------------------
// More frames than one file may hold.

TEST(GltfWriterParts, PartPathsNumberTheFiles) {
  EXPECT_EQ(part_paths("out/anim.glb", 2),
            (std::vector<std::string>{"out/anim_part001.glb", "out/anim_part002.glb"}));
  EXPECT_EQ(part_paths("a.b/c", 1), std::vector<std::string>{"a.b/c_part001"});
}

TEST(GltfWriterParts, ALongAnimationIsSplitIntoPlayableParts) {
  ScratchDir dir;
  const MeshFile source = box_file();
  const Frames frames = affine_frames(source, 301);  // 300 targets
  const std::vector<std::string> written =
      write_gltf_animation_parts(dir / "long.glb", source, frames, options_at(kFps), 128);
  EXPECT_EQ(written, part_paths(dir / "long.glb", 3));
  EXPECT_EQ(dir.files(),
            (std::vector<std::string>{"long_part001.glb", "long_part002.glb", "long_part003.glb"}));
  const int expected_targets[] = {128, 128, 44};
  for (int p = 0; p < 3; ++p) {
    SCOPED_TRACE(written[p]);
    const tinygltf::Model model = load(written[p]);
    const tinygltf::Primitive& primitive = the_primitive(model);
    ASSERT_EQ(primitive.targets.size(), static_cast<size_t>(expected_targets[p]));
    const tinygltf::Value& names = model.meshes[0].extras.Get("targetNames");
    EXPECT_EQ(names.Get(0).Get<std::string>(), target_name_for_test(128 * p + 1));
    // The base is the part's first frame; its first target the next frame.
    const auto base = vec3s_of(model, primitive.attributes.at("POSITION"));
    const auto delta = vec3s_of(model, primitive.targets[0].at("POSITION"));
    for (int v = 0; v < 8; ++v) {
      EXPECT_LT((base[v].cast<double>() - frames[128 * p][v]).norm(), 1e-6);
      EXPECT_LT(((base[v] + delta[v]).cast<double>() - frames[128 * p + 1][v]).norm(), 1e-6);
    }
    EXPECT_EQ(floats_of(model, model.animations[0].samplers[0].input).front(), 0.0f);
    EXPECT_TRUE(passes_gltf_validator(written[p]));
  }
}

TEST(GltfWriterParts, RefusesTargetsPerPartOutOfRange) {
  ScratchDir dir;
  const MeshFile source = box_file();
  expect_output_error(
      [&] { write_gltf_animation_parts(dir / "x.glb", source, affine_frames(source, 3), {}, 257); },
      "257 morph targets per file (expected 1 to 256)", false);
  EXPECT_TRUE(dir.files().empty());
}

}  // namespace
}  // namespace shellmorph
