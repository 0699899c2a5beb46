#include "mesh_io.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "errors.h"
#include "gltf_validator.h"
#include "source_asset.h"
#include "test_meshes.h"
#include "textured_gltf.h"
#include "validation.h"

namespace shellmorph {
namespace {

// The unit box as six quads, counter-clockwise seen from outside; vertex v
// is at (bit 0, bit 1, bit 2) of v.
const std::vector<std::vector<int>> kBoxQuads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                 {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};

std::string box_obj() {
  std::ostringstream text;
  text << "# unit box\n";
  for (int v = 0; v < 8; ++v)
    text << "v " << (v & 1) << ' ' << ((v >> 1) & 1) << ' ' << ((v >> 2) & 1) << '\n';
  for (const auto& quad : kBoxQuads) {
    text << 'f';
    for (int v : quad) text << ' ' << v + 1;
    text << '\n';
  }
  return text.str();
}

void expect_closed_box(const MeshFile& file) {
  EXPECT_EQ(file.mesh.vertex_count(), 8);
  EXPECT_EQ(file.mesh.triangle_count(), 12);
  EXPECT_EQ(file.welded_index.size(), file.file_positions.size());
  for (std::size_t v = 0; v < file.file_positions.size(); ++v) {
    EXPECT_EQ(file.mesh.positions[file.welded_index[v]], file.file_positions[v]);
  }
  EXPECT_NO_THROW(validate_mesh(file));
}

TEST(MeshIoObj, QuadsAreFanTriangulatedInOrder) {
  const MeshFile file = read_mesh(write_temp_file("box.obj", box_obj()));
  expect_closed_box(file);
  ASSERT_EQ(file.file_positions.size(), 8u);
  EXPECT_EQ(file.file_positions[5], Vec3(1, 0, 1));
  EXPECT_EQ(file.mesh.triangles[0], (Triangle{0, 2, 3}));
  EXPECT_EQ(file.mesh.triangles[1], (Triangle{0, 3, 1}));
  EXPECT_EQ(file.source_face, (std::vector<int>{0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5}));
  EXPECT_EQ(file.file_triangles, file.mesh.triangles);  // no duplicates: numbering kept
}

TEST(MeshIoObj, ExtensionIsCaseInsensitive) {
  const MeshFile file = read_mesh(write_temp_file("BOX.OBJ", box_obj()));
  EXPECT_EQ(file.mesh.triangle_count(), 12);
}

TEST(MeshIoObj, DuplicatePositionsWeldInOrderOfFirstOccurrence) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\nv 5 5 5\n"
      "f 1 2 3\nf 4 5 3\n";
  const MeshFile file = read_mesh(write_temp_file("seam.obj", obj));
  EXPECT_EQ(file.welded_index, (std::vector<int>{0, 1, 2, 1, 3, 4}));
  EXPECT_EQ(file.mesh.vertex_count(), 5);  // the unreferenced vertex is kept
  EXPECT_EQ(file.mesh.positions[3], Vec3(1, 1, 0));
  EXPECT_EQ(file.file_triangles[1], (Triangle{3, 4, 2}));
  EXPECT_EQ(file.mesh.triangles[1], (Triangle{1, 3, 2}));
}

TEST(MeshIoObj, FaceWithMissingVertexNamesFaceAndVertex) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 9\n";
  const std::string path = write_temp_file("missing_vertex.obj", obj);
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ":6: face 1 refers to vertex 8, which does not exist", "below 4"});
}

TEST(MeshIoObj, RelativeAndSlashedReferences) {
  const std::string obj =
      "v 0 0 0\nv +1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf -3/1/1 -2//1 -1/1\nv 0 0 1e0\nf 1 4 2\n";
  const MeshFile file = read_mesh(write_temp_file("relative.obj", obj));
  EXPECT_EQ(file.mesh.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(file.mesh.triangles[1], (Triangle{0, 3, 1}));
}

// OpenMesh's OBJ reader drops these lines without failing, which would
// renumber the vertices or faces after them; the cross-check names them.
TEST(MeshIoObj, NonFiniteVertexLineNamesLineAndVertex) {
  const std::string path = write_temp_file("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ":2: vertex 1 has a non-finite coordinate (1, nan, 0) (expected finite numbers)"});
}

TEST(MeshIoObj, MalformedNumberNamesLine) {
  const std::string path = write_temp_file("typo.obj", "v 0 0 0\nv 1 0 0\nv 0 1,5 0\nf 1 2 3\n");
  expect_error_containing<InputError>(
      [&] { read_mesh(path); }, {path + ":3: '1,5' is not a number (expected x y z of a vertex)"});
}

TEST(MeshIoObj, FaceWithTwoDistinctVerticesNamesLine) {
  const std::string path =
      write_temp_file("sliver.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 2\n");
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ":5: face 1 has fewer than three distinct vertices (expected a polygon)"});
}

TEST(MeshIoObj, EmptyFileIsAnEmptyMesh) {
  const std::string path = write_temp_file("empty.obj", "# nothing\n");
  expect_error_containing<InputError>([&] { read_mesh(path); },
                                      {path + ": empty mesh (expected at least one triangle)"});
}

TEST(MeshIoObj, VerticesWithoutFacesAreAnEmptyMesh) {
  const std::string path = write_temp_file("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  expect_error_containing<InputError>([&] { read_mesh(path); }, {path + ": empty mesh"});
}

TEST(MeshIoOff, ReadsTrianglesAndPolygons) {
  const std::string off =
      "OFF\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n"
      "4 0 3 2 1\n3 0 1 4\n3 1 2 4\n";
  const MeshFile file = read_mesh(write_temp_file("open.off", off));
  EXPECT_EQ(file.mesh.vertex_count(), 5);
  EXPECT_EQ(file.mesh.triangle_count(), 4);
  EXPECT_EQ(file.source_face, (std::vector<int>{0, 0, 1, 2}));
  EXPECT_EQ(file.mesh.positions[4], Vec3(0.5, 0.5, 1));
  EXPECT_NO_THROW(validate_mesh(file));
}

TEST(MeshIoOff, IndexOutOfRangeNamesFace) {
  const std::string off = "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n";
  const std::string path = write_temp_file("bad_index.off", off);
  expect_error_containing<InputError>(
      [&] { read_mesh(path); }, {path + ":7: face 1 refers to vertex '7', which does not exist"});
}

TEST(MeshIoOff, BlankLinesAndTrailingCommentsOnVertexLines) {
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0 # inline\n\n0 1 0\n3 0 1 2\n";
  const MeshFile file = read_mesh(write_temp_file("header.off", off));
  EXPECT_EQ(file.mesh.vertex_count(), 3);
  EXPECT_EQ(file.mesh.triangle_count(), 1);
}

TEST(MeshIoOff, FaceColorsAfterACoffHeader) {
  const std::string off =
      "COFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0 255 0 0\n0 1 0\n"
      "3 0 1 2 255 0 0\n3 0 2 3 0.5 0.5 0.5 1.0\n";
  const MeshFile file = read_mesh(write_temp_file("colors.off", off));
  EXPECT_EQ(file.mesh.vertex_count(), 4);
  EXPECT_EQ(file.mesh.triangle_count(), 2);
  EXPECT_EQ(file.mesh.triangles[1], (Triangle{0, 2, 3}));
}

// OpenMesh reads what follows a face's vertex numbers as the next face's
// vertex count: colors shift every face after them, and a negative word
// (found by the fuzzer) makes it collect four billion vertex numbers.
TEST(MeshIoOff, WordsAfterTheFaceVerticesNeedACoffHeader) {
  for (const std::string extra : {"-5", "255 0 0", "# comment", "3"}) {
    const std::string path = write_temp_file(
        "extra.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 " + extra + "\n3 0 2 3\n");
    const std::string first = extra.substr(0, extra.find(' '));
    expect_error_containing<InputError>(
        [&] { read_mesh(path); },
        {path + ":7: face 0 has '" + first + "' after its 3 vertex numbers (expected nothing more",
         "COFF header"});
  }
}

// OpenMesh reads an NOFF normal from the stream: a short line would take
// the next vertex's numbers and shift everything after it.
TEST(MeshIoOff, NoffVertexLinesNeedTheirNormal) {
  const std::string path =
      write_temp_file("normals.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0\n0 1 0 0 0 1\n3 0 1 2\n");
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ":4: vertex 1 has 3 numbers (expected x y z and a normal after an NOFF header)"});
  const std::string good = write_temp_file(
      "normals.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n");
  EXPECT_EQ(read_mesh(good).mesh.positions[1], Vec3(1, 0, 0));
}

TEST(MeshIoOff, FourCoordinatesAreNamedUnsupported) {
  const std::string path =
      write_temp_file("four.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n");
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ":1: '4OFF' is not a supported OFF header", "4OFF and nOFF, are not read"});
}

TEST(MeshIoOff, CommentLineInsideDataIsRejected) {
  // OpenMesh would read the comment as a vertex and invent face numbers.
  const std::string path =
      write_temp_file("comment.off", "OFF\n3 1 0\n# x\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expect_error_containing<InputError>([&] { read_mesh(path); },
                                      {path + ":3: comment line inside the OFF data"});
}

TEST(MeshIoOff, CountsOnTheHeaderLineAreRejected) {
  // OpenMesh reads such a file as an empty mesh.
  const std::string path =
      write_temp_file("one_line.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expect_error_containing<InputError>([&] { read_mesh(path); },
                                      {path + ":1: bad OFF header (expected 'OFF' alone"});
}

// OpenMesh's OFF reader would invent vertex numbers from uninitialized memory.
TEST(MeshIoOff, TruncatedFile) {
  const std::string path = write_temp_file("truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n");
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ": truncated: the header promises 4 vertices and 2 faces, the file has 3 data "
              "lines"});
}

TEST(MeshIoOff, NonFiniteVertexNamesLine) {
  const std::string path =
      write_temp_file("nan.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n");
  expect_error_containing<InputError>(
      [&] { read_mesh(path); }, {path + ":5: vertex 2 has a non-finite coordinate (0, nan, 0)"});
}

TEST(MeshIoOff, FaceWithRepeatedVertexReachesValidation) {
  // OpenMesh's own mesh would drop this face; the recorded lists keep it.
  const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 1 1 3\n";
  const std::string path = write_temp_file("repeated.off", off);
  const MeshFile file = read_mesh(path);
  EXPECT_EQ(file.mesh.triangle_count(), 2);
  expect_error_containing<TopologyError>([&] { validate_mesh(file); },
                                         {path + ": face 1 uses vertex 1 twice"});
}

std::string ply_header(int vertices, int faces) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

TEST(MeshIoPly, ReadsAsciiPolygons) {
  std::string ply = ply_header(8, 6);
  for (int v = 0; v < 8; ++v) {
    ply += std::to_string(v & 1) + " " + std::to_string((v >> 1) & 1) + " " +
           std::to_string((v >> 2) & 1) + "\n";
  }
  for (const auto& quad : kBoxQuads) {
    ply += "4 " + std::to_string(quad[0]) + " " + std::to_string(quad[1]) + " " +
           std::to_string(quad[2]) + " " + std::to_string(quad[3]) + "\n";
  }
  const MeshFile file = read_mesh(write_temp_file("box.ply", ply));
  expect_closed_box(file);
  EXPECT_EQ(file.file_positions[6], Vec3(0, 1, 1));
}

TEST(MeshIoPly, IndexOutOfRangeNamesFace) {
  const std::string ply = ply_header(3, 2) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 9\n";
  const std::string path = write_temp_file("bad_index.ply", ply);
  expect_error_containing<InputError>([&] { read_mesh(path); },
                                      {path + ": face 1 refers to vertex 9"});
}

//! The box's twelve triangles, each with its own three corners (as in STL).
std::vector<std::array<Vec3, 3>> box_facets() {
  const TriangleMesh box = unit_box();
  std::vector<std::array<Vec3, 3>> facets;
  for (const Triangle& t : box.triangles) {
    facets.push_back({box.positions[t[0]], box.positions[t[1]], box.positions[t[2]]});
  }
  return facets;
}

std::string ascii_stl(const std::vector<std::array<Vec3, 3>>& facets) {
  std::ostringstream text;
  text << "solid box\n";
  for (const auto& facet : facets) {
    text << "facet normal 0 0 0\n outer loop\n";
    for (const Vec3& p : facet)
      text << "  vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    text << " endloop\nendfacet\n";
  }
  text << "endsolid box\n";
  return text.str();
}

std::string binary_stl(const std::vector<std::array<Vec3, 3>>& facets) {
  std::string bytes(80, '\0');  // a header starting with "solid" would read as ASCII
  const auto append = [&bytes](const void* data, std::size_t size) {
    bytes.append(static_cast<const char*>(data), size);
  };
  const std::uint32_t count = static_cast<std::uint32_t>(facets.size());
  append(&count, sizeof(count));
  for (const auto& facet : facets) {
    const float normal[3] = {0, 0, 0};
    append(normal, sizeof(normal));
    for (const Vec3& p : facet) {
      const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                            static_cast<float>(p.z())};
      append(xyz, sizeof(xyz));
    }
    const std::uint16_t attributes = 0;
    append(&attributes, sizeof(attributes));
  }
  return bytes;
}

TEST(MeshIoStl, AsciiFacetsWeldIntoClosedBox) {
  expect_closed_box(read_mesh(write_temp_file("box_ascii.stl", ascii_stl(box_facets()))));
}

TEST(MeshIoStl, BinaryFacetsWeldIntoClosedBox) {
  expect_closed_box(read_mesh(write_temp_file("box_binary.stl", binary_stl(box_facets()))));
}

// OpenMesh's STL reader would merge the NaN corner into another vertex.
TEST(MeshIoStl, BinaryNonFiniteCoordinateNamesFacet) {
  std::vector<std::array<Vec3, 3>> facets = box_facets();
  facets[3][1].y() = std::numeric_limits<double>::quiet_NaN();
  const std::string path = write_temp_file("nan.stl", binary_stl(facets));
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ": facet 3 corner 1 has a non-finite coordinate (1, nan, 1)"});
}

// OpenMesh's ASCII STL reader would drop the facet.
TEST(MeshIoStl, AsciiNonFiniteCoordinateNamesLine) {
  std::vector<std::array<Vec3, 3>> facets = box_facets();
  facets[0][2].x() = std::numeric_limits<double>::infinity();
  const std::string path = write_temp_file("inf.stl", ascii_stl(facets));
  expect_error_containing<InputError>(
      [&] { read_mesh(path); }, {path + ":6: vertex has a non-finite coordinate (inf, 0, 0)"});
}

TEST(MeshIoFile, UnsupportedExtension) {
  expect_error_containing<InputError>(
      [] { read_mesh("mesh.xyz"); },
      {"mesh.xyz: unsupported format '.xyz' (expected .obj, .off, .ply, .stl, .gltf or .glb)"});
}

TEST(MeshIoFile, MissingFile) {
  const std::string path = temp_dir() + "/does_not_exist.obj";
  expect_error_containing<InputError>([&] { read_mesh(path); },
                                      {path + ": cannot open (No such file or directory)"});
}

TEST(MeshIoFile, DirectoryIsNotAMesh) {
  const std::string path = temp_dir() + "/a_directory.obj";
  std::filesystem::create_directories(path);
  expect_error_containing<InputError>([&] { read_mesh(path); }, {path + ": cannot open"});
}

TEST(MeshIoWeld, NegativeZeroWeldsWithZero) {
  const MeshFile file = make_mesh_file(
      "zeros", {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-0.0, 0, 0)}, {{0, 1, 2}});
  EXPECT_EQ(file.welded_index, (std::vector<int>{0, 1, 2, 0}));
}

TEST(MeshIoWeld, FaceWithTwoVerticesIsRejected) {
  expect_error_containing<InputError>(
      [] {
        make_mesh_file("line", {Vec3(0, 0, 0), Vec3(1, 0, 0)}, {{0, 1}});
      },
      {"line: face 0 has 2 vertices (expected at least 3)"});
}

// ---------------------------------------------------------------------------
// glTF fixtures, written by tinygltf itself.

struct GltfBox {
  std::vector<Vec3> positions;         //!< 24: four per side, split as at UV seams
  std::vector<std::uint32_t> indices;  //!< 36
};

GltfBox split_box() {
  GltfBox box;
  for (const auto& quad : kBoxQuads) {
    const std::uint32_t base = static_cast<std::uint32_t>(box.positions.size());
    for (int v : quad) box.positions.emplace_back(v & 1, (v >> 1) & 1, (v >> 2) & 1);
    for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) box.indices.push_back(base + k);
  }
  return box;
}

//! Options for the glTF fixture; each field makes one kind of file.
struct GltfOptions {
  int index_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;  //!< or -1 for no indices
  int position_type = TINYGLTF_COMPONENT_TYPE_FLOAT;        //!< anything else is an error
  std::size_t position_stride = 0;  //!< 0: packed; else interleaved with padding
  int mode = TINYGLTF_MODE_TRIANGLES;
  std::size_t position_count_extra = 0;  //!< claims more positions than stored
};

void append_bytes(std::vector<unsigned char>& data, const void* bytes, std::size_t size) {
  const auto* begin = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), begin, begin + size);
}

tinygltf::Model gltf_model(const std::vector<Vec3>& positions,
                           const std::vector<std::uint32_t>& indices, const GltfOptions& options) {
  tinygltf::Model model;
  tinygltf::Buffer buffer;
  const std::size_t stride = options.position_stride != 0 ? options.position_stride : 12;
  for (const Vec3& p : positions) {
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z())};
    append_bytes(buffer.data, xyz, sizeof(xyz));
    buffer.data.resize(buffer.data.size() + stride - sizeof(xyz), 0);
  }
  tinygltf::BufferView position_view;
  position_view.buffer = 0;
  position_view.byteLength = buffer.data.size();
  position_view.byteStride = options.position_stride;
  position_view.target = TINYGLTF_TARGET_ARRAY_BUFFER;
  model.bufferViews.push_back(position_view);

  tinygltf::Accessor position_accessor;
  position_accessor.bufferView = 0;
  position_accessor.componentType = options.position_type;
  position_accessor.type = TINYGLTF_TYPE_VEC3;
  position_accessor.count = positions.size() + options.position_count_extra;
  position_accessor.minValues = {0, 0, 0};
  position_accessor.maxValues = {1, 1, 1};
  model.accessors.push_back(position_accessor);

  tinygltf::Primitive primitive;
  primitive.attributes["POSITION"] = 0;
  primitive.mode = options.mode;
  if (options.index_type >= 0) {
    tinygltf::BufferView index_view;
    index_view.buffer = 0;
    index_view.byteOffset = buffer.data.size();
    for (const std::uint32_t index : indices) {
      if (options.index_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
        buffer.data.push_back(static_cast<unsigned char>(index));
      } else if (options.index_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        const std::uint16_t value = static_cast<std::uint16_t>(index);
        append_bytes(buffer.data, &value, sizeof(value));
      } else {
        append_bytes(buffer.data, &index, sizeof(index));
      }
    }
    index_view.byteLength = buffer.data.size() - index_view.byteOffset;
    index_view.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
    model.bufferViews.push_back(index_view);
    while (buffer.data.size() % 4 != 0) buffer.data.push_back(0);

    tinygltf::Accessor index_accessor;
    index_accessor.bufferView = 1;
    index_accessor.componentType = options.index_type;
    index_accessor.type = TINYGLTF_TYPE_SCALAR;
    index_accessor.count = indices.size();
    model.accessors.push_back(index_accessor);
    primitive.indices = 1;
  }
  model.buffers.push_back(buffer);

  tinygltf::Mesh mesh;
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.asset.version = "2.0";
  return model;
}

std::string write_gltf(const std::string& name, const tinygltf::Model& model) {
  const std::string path = temp_dir() + "/" + name;
  const bool binary = name.size() > 4 && name.substr(name.size() - 4) == ".glb";
  tinygltf::TinyGLTF writer;
  EXPECT_TRUE(writer.WriteGltfSceneToFile(&model, path, true, true, true, binary));
  return path;
}

std::string write_box_gltf(const std::string& name, const GltfOptions& options = {}) {
  const GltfBox box = split_box();
  return write_gltf(name, gltf_model(box.positions, box.indices, options));
}

TEST(MeshIoGltf, EmbeddedBufferSeamVerticesWeld) {
  const MeshFile file = read_mesh(write_box_gltf("box.gltf"));
  EXPECT_EQ(file.file_positions.size(), 24u);
  expect_closed_box(file);
  EXPECT_EQ(file.source_face[11], 11);  // glTF faces are its triangles
  // Welded vertices are numbered by first occurrence: side 0 is 0, 2, 3, 1.
  EXPECT_EQ(file.welded_index[0], 0);
  EXPECT_EQ(file.welded_index[3], 3);
  EXPECT_EQ(file.mesh.positions[3], Vec3(1, 0, 0));
}

TEST(MeshIoGltf, BinaryInterleavedUnsignedBytes) {
  GltfOptions options;
  options.index_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  options.position_stride = 24;
  expect_closed_box(read_mesh(write_box_gltf("box.glb", options)));
}

TEST(MeshIoGltf, UnsignedIntIndicesAndDefaultMode) {
  GltfOptions options;
  options.index_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  options.mode = -1;
  expect_closed_box(read_mesh(write_box_gltf("box_uint.gltf", options)));
}

TEST(MeshIoGltf, UnindexedTriangles) {
  const GltfBox box = split_box();
  std::vector<Vec3> corners;
  for (const std::uint32_t index : box.indices) corners.push_back(box.positions[index]);
  GltfOptions options;
  options.index_type = -1;
  expect_closed_box(read_mesh(write_gltf("soup.gltf", gltf_model(corners, {}, options))));
}

TEST(MeshIoGltf, IndexOutOfRangeNamesAccessorAndElement) {
  GltfBox box = split_box();
  box.indices[7] = 24;
  const std::string path = write_gltf("bad_index.gltf", gltf_model(box.positions, box.indices, {}));
  expect_error_containing<InputError>(
      [&] { read_mesh(path); }, {path + ": accessor 1 (indices) element 7 is 24", "below 24"});
}

TEST(MeshIoGltf, PositionsMustBeFloat) {
  GltfOptions options;
  options.position_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  const std::string path = write_box_gltf("short_positions.gltf", options);
  expect_error_containing<InputError>([&] { read_mesh(path); },
                                      {path + ": accessor 0 (POSITION) is not float VEC3"});
}

TEST(MeshIoGltf, AccessorLargerThanBufferView) {
  GltfOptions options;
  options.position_count_extra = 1;
  const std::string path = write_box_gltf("short_buffer.gltf", options);
  // tinygltf may catch this itself; either way the message names the file.
  expect_error_containing<InputError>([&] { read_mesh(path); }, {path + ": "});
}

TEST(MeshIoGltf, PointsOnlyHasNoTriangles) {
  GltfOptions options;
  options.mode = TINYGLTF_MODE_POINTS;
  const std::string path = write_box_gltf("points.gltf", options);
  expect_error_containing<InputError>([&] { read_mesh(path); },
                                      {path + ": mesh 0 has no TRIANGLES primitive"});
}

TEST(MeshIoGltf, NoMesh) {
  const std::string path =
      write_temp_file("no_mesh.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{}]})");
  expect_error_containing<InputError>([&] { read_mesh(path); }, {path + ": no mesh"});
}

TEST(MeshIoGltf, MalformedJson) {
  const std::string path = write_temp_file("broken.gltf", "{\"asset\": {\"version\": ");
  expect_error_containing<InputError>([&] { read_mesh(path); }, {path + ": cannot read glTF: "});
}

TEST(MeshIoGltf, NonFinitePositionNamesVertex) {
  GltfBox box = split_box();
  box.positions[5].z() = std::numeric_limits<double>::infinity();
  const std::string path = write_gltf("inf.gltf", gltf_model(box.positions, box.indices, {}));
  expect_error_containing<InputError>(
      [&] { read_mesh(path); }, {path + ": vertex 5 has a non-finite coordinate (1, 0, inf)"});
}

// ---------------------------------------------------------------------------
// What a glTF file carries beyond positions, kept for the output.

TEST(MeshIoGltfAsset, AttributesMaterialImagesAndNodesAreKept) {
  const std::string path = write_textured_box("asset.gltf");
  EXPECT_TRUE(passes_gltf_validator(path));  // the fixture itself is valid glTF
  const MeshFile file = read_mesh(path);
  ASSERT_NE(file.asset, nullptr);
  const SourceAsset& asset = *file.asset;
  std::vector<std::string> names;
  for (const auto& [name, attribute] : asset.attributes) {
    names.push_back(name + "/" + std::to_string(attribute.components));
    EXPECT_EQ(attribute.values.size(), 24u * attribute.components) << name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"COLOR_0/4", "NORMAL/3", "TANGENT/4", "TEXCOORD_0/2",
                                             "TEXCOORD_1/2"}));
  // Vertex 4 is side 1's first corner: normalized bytes (40, 0, 200, 255).
  const std::vector<float>& color = asset.attributes.at("COLOR_0").values;
  EXPECT_EQ(std::vector<float>(color.begin() + 16, color.begin() + 20),
            (std::vector<float>{40 / 255.0f, 0, 200 / 255.0f, 1}));
  EXPECT_TRUE(asset.file_vertex.empty());  // glTF: the file's own layout
  EXPECT_EQ(asset.mesh_name, "box");
  EXPECT_EQ(asset.material, 0);
  ASSERT_EQ(asset.materials.materials.size(), 1u);
  EXPECT_EQ(asset.materials.materials[0].name, "painted");
  ASSERT_EQ(asset.materials.images.size(), 1u);
  const std::vector<unsigned char>& bytes = asset.materials.images[0].image;
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), textured_box_png());
  EXPECT_EQ(asset.materials.extensionsUsed, std::vector<std::string>{"KHR_texture_transform"});
  ASSERT_EQ(asset.node_path.size(), 2u);
  EXPECT_EQ(asset.node_path[0].name, "root");
  EXPECT_EQ(asset.node_path[1].name, "box");
  EXPECT_TRUE(asset.node_path[1].children.empty());
  EXPECT_EQ(asset.node_path[1].mesh, -1);  // the writer decides what it draws
  EXPECT_TRUE(asset.dropped.empty());
  EXPECT_EQ(unkept_warning(file), "");
}

TEST(MeshIoGltfAsset, ExternalImageIsReadAndRecognized) {
  TexturedBoxOptions options;
  options.external_image = true;
  const std::string path = write_textured_box("external.glb", options);
  EXPECT_TRUE(passes_gltf_validator(path));
  const MeshFile file = read_mesh(path);
  const tinygltf::Image& image = file.asset->materials.images.at(0);
  EXPECT_EQ(std::string(image.image.begin(), image.image.end()), textured_box_png());
  EXPECT_EQ(image.mimeType, "image/png");
}

TEST(MeshIoGltfAsset, WhatTheOutputCannotCarryIsListed) {
  TexturedBoxOptions options;
  options.joints = true;
  const MeshFile file = read_mesh(write_textured_box("skinned.gltf", options));
  EXPECT_EQ(file.asset->dropped, (std::vector<std::string>{"JOINTS_0", "WEIGHTS_0"}));
  EXPECT_EQ(unkept_warning(file),
            "warning: " + file.path + ": not kept in the output: JOINTS_0, WEIGHTS_0");
}

TEST(MeshIoGltfSelection, SeveralMeshesNeedAChoiceAndTheErrorListsThem) {
  TexturedBoxOptions options;
  options.extra_meshes = 1;
  const std::string path = write_textured_box("two_meshes.gltf", options);
  const std::string listing =
      "mesh 0 \"box\" (1 primitive: 0 TRIANGLES 24 vertices); "
      "mesh 1 \"box1\" (1 primitive: 0 TRIANGLES 24 vertices)";
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ": 2 meshes (expected one, or --mesh NAME or INDEX to choose): " + listing});
  MeshSelection by_name;
  by_name.mesh = "box1";
  EXPECT_EQ(read_mesh(path, by_name).asset->mesh_name, "box1");
  MeshSelection by_index;
  by_index.mesh = "1";
  EXPECT_EQ(read_mesh(path, by_index).asset->mesh_name, "box1");
  MeshSelection missing;
  missing.mesh = "lid";
  expect_error_containing<InputError>(
      [&] { read_mesh(path, missing); },
      {path + ": no mesh named or numbered 'lid' (expected one of: " + listing + ")"});
}

TEST(MeshIoGltfSelection, SeveralTrianglePrimitivesNeedAChoice) {
  TexturedBoxOptions options;
  options.extra_primitives = 1;
  const std::string path = write_textured_box("two_primitives.glb", options);
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ": mesh 0 has 2 TRIANGLES primitives (expected one, or --primitive N to choose): " +
       "mesh 0 \"box\" (2 primitives: 0 TRIANGLES 24 vertices, 1 TRIANGLES 24 vertices)"});
  MeshSelection second;
  second.primitive = 1;
  EXPECT_EQ(read_mesh(path, second).file_positions.size(), 24u);
  MeshSelection third;
  third.primitive = 2;
  expect_error_containing<InputError>([&] { read_mesh(path, third); },
                                      {path + ": mesh 0 has no primitive 2 (expected one of: "});
}

TEST(MeshIoGltfSelection, AChosenPrimitiveMustDrawTriangles) {
  GltfOptions options;
  options.mode = TINYGLTF_MODE_POINTS;
  const std::string path = write_box_gltf("points_chosen.gltf", options);
  MeshSelection first;
  first.primitive = 0;
  expect_error_containing<InputError>(
      [&] { read_mesh(path, first); },
      {path + ": mesh 0 primitive 0 draws POINTS (expected TRIANGLES, mode 4)"});
}

TEST(MeshIoGltfSelection, OtherFormatsIgnoreTheSelection) {
  MeshSelection selection;
  selection.mesh = "body";
  selection.primitive = 3;
  EXPECT_EQ(read_mesh(write_temp_file("plain.obj", box_obj()), selection).mesh.vertex_count(), 8);
}

// ---------------------------------------------------------------------------
// OBJ texture coordinates and normals per corner.

const std::string kCutSquare =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\nvt 0.25 0.75\nvt 0 1\n"
    "f 1/1 2/2 3/3\nf 1/4 3/5 4/6\n";

TEST(MeshIoObjCorners, CornersWithDifferentUvsSplitTheOutputLayoutOnly) {
  const MeshFile file = read_mesh(write_temp_file("cut.obj", kCutSquare));
  EXPECT_EQ(file.file_positions.size(), 4u);
  EXPECT_EQ(file.file_triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
  ASSERT_NE(file.asset, nullptr);
  EXPECT_EQ(file.asset->file_vertex, (std::vector<int>{0, 0, 1, 2, 2, 3}));
  EXPECT_EQ(file.asset->triangles, (std::vector<Triangle>{{0, 2, 3}, {1, 4, 5}}));
  EXPECT_EQ(file.asset->attributes.count("NORMAL"), 0u);
  EXPECT_EQ(file.asset->attributes.at("TEXCOORD_0").values,
            (std::vector<float>{0, 1, 0.5, 0.5, 1, 1, 1, 0, 0.25, 0.25, 0, 0}));
}

TEST(MeshIoObjCorners, AgreeingCornersKeepTheFileLayout) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nvt 0 0\nvt 1 0\nvt 0 1\n"
      "f 1/1/1 2/2/1 3/3/1\n";
  const MeshFile file = read_mesh(write_temp_file("agree.obj", obj));
  ASSERT_NE(file.asset, nullptr);
  EXPECT_TRUE(file.asset->file_vertex.empty());
  EXPECT_EQ(file.asset->attributes.at("NORMAL").values,
            (std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}));  // normalized
  EXPECT_EQ(file.asset->attributes.at("TEXCOORD_0").values, (std::vector<float>{0, 1, 1, 1, 0, 0}));
}

TEST(MeshIoObjCorners, QuadCornersAreTriangulatedLikeTheFaces) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\n"
      "f 1//1 2//1 3//1 4//1\nf 1//2 4//2 3//2\n";
  const MeshFile file = read_mesh(write_temp_file("quad.obj", obj));
  EXPECT_EQ(file.file_triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}, {0, 3, 2}}));
  EXPECT_EQ(file.asset->file_vertex, (std::vector<int>{0, 0, 1, 2, 2, 3, 3}));
  EXPECT_EQ(file.asset->triangles, (std::vector<Triangle>{{0, 2, 3}, {0, 3, 5}, {1, 6, 4}}));
}

TEST(MeshIoObjCorners, UvsOnSomeCornersOnlyAreNotKept) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nmtllib box.mtl\nf 1/1 2 3\n";
  const MeshFile file = read_mesh(write_temp_file("partial.obj", obj));
  ASSERT_NE(file.asset, nullptr);
  EXPECT_TRUE(file.asset->attributes.empty());
  EXPECT_EQ(file.asset->dropped, (std::vector<std::string>{"OBJ materials (mtllib/usemtl)",
                                                           "vt (not on every face corner)"}));
}

TEST(MeshIoObjCorners, BadTextureReferenceNamesLineAndCorner) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/9\n";
  const std::string path = write_temp_file("bad_vt.obj", obj);
  expect_error_containing<InputError>(
      [&] { read_mesh(path); },
      {path + ":5: '3/9' refers to texture coordinate 8, which does not exist (expected a number "
              "below 1, counted from 0)"});
}

TEST(MeshIoObjCorners, PlainObjHasNoAsset) {
  EXPECT_EQ(read_mesh(write_temp_file("plain_box.obj", box_obj())).asset, nullptr);
}

}  // namespace
}  // namespace shellmorph
