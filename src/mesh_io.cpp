#include "mesh_io.h"

// OpenMesh's property vectors trip GCC 12's -Wmaybe-uninitialized inside
// OpenMesh's own headers; the warning says nothing about this file.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#pragma GCC diagnostic pop
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <locale>
#include <numeric>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "errors.h"
#include "validation.h"

namespace shellmorph {
namespace {

const char* const kExpectedFormats = "expected .obj, .off, .ply, .stl, .gltf or .glb";

//! A file's own vertices and polygons, before triangulation and welding.
struct RawMesh {
  std::vector<Vec3> positions;             //!< in file order
  std::vector<std::vector<int>> polygons;  //!< file vertex numbers, file order
};

std::string lowercase_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

//! Readers report a missing file vaguely or not at all, so it is checked first.
void check_readable(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw InputError(path + ": cannot open (Is a directory)");
  }
  std::ifstream stream(path, std::ios::binary);
  if (!stream) {
    const int code = errno;
    throw InputError(path + ": cannot open (" +
                     (code != 0 ? std::strerror(code) : "unreadable file") + ")");
  }
}

// ---------------------------------------------------------------------------
// OpenMesh route

using OpenMeshPolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

//! Records the vertices and faces exactly as the reader delivers them. The
//! mesh behind ImporterT drops or splits non-manifold and degenerate faces,
//! which would hide bad input from validation; the recorded lists do not.
class RecordingImporter : public OpenMesh::IO::ImporterT<OpenMeshPolyMesh> {
 public:
  using Base = OpenMesh::IO::ImporterT<OpenMeshPolyMesh>;
  using Base::VHandles;

  explicit RecordingImporter(OpenMeshPolyMesh& mesh) : Base(mesh) {}

  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3f& point) override {
    return record(Base::add_vertex(point), Vec3(point[0], point[1], point[2]));
  }
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3d& point) override {
    return record(Base::add_vertex(point), Vec3(point[0], point[1], point[2]));
  }
  //! The PLY reader adds a vertex first and sets its point afterwards.
  OpenMesh::VertexHandle add_vertex() override { return record(Base::add_vertex(), Vec3::Zero()); }
  void set_point(OpenMesh::VertexHandle handle, const OpenMesh::Vec3f& point) override {
    Base::set_point(handle, point);
    const int vertex = file_vertex(handle);
    if (vertex >= 0) raw_.positions[vertex] = Vec3(point[0], point[1], point[2]);
  }

  OpenMesh::FaceHandle add_face(const VHandles& handles) override {
    std::vector<int> polygon;
    polygon.reserve(handles.size());
    for (const OpenMesh::VertexHandle handle : handles) {
      polygon.push_back(file_vertex(handle));
      if (polygon.back() < 0 && bad_face_ < 0) {
        bad_face_ = static_cast<int>(raw_.polygons.size());
        bad_vertex_ = handle.idx();
      }
    }
    raw_.polygons.push_back(std::move(polygon));
    return Base::add_face(handles);
  }

  const RawMesh& raw() const { return raw_; }
  //! The first face that refers to a vertex the file does not have, or -1.
  int bad_face() const { return bad_face_; }
  //! The vertex number that face refers to, as the reader gave it.
  int bad_vertex() const { return bad_vertex_; }

 private:
  OpenMesh::VertexHandle record(OpenMesh::VertexHandle handle, const Vec3& position) {
    if (handle.idx() >= static_cast<int>(file_vertex_of_handle_.size())) {
      file_vertex_of_handle_.resize(handle.idx() + 1, -1);
    }
    file_vertex_of_handle_[handle.idx()] = static_cast<int>(raw_.positions.size());
    raw_.positions.push_back(position);
    return handle;
  }

  //! -1 for handles the reader invented (an index out of range in the file)
  //! and for vertices the base importer added on its own.
  int file_vertex(OpenMesh::VertexHandle handle) const {
    const int index = handle.idx();
    if (index < 0 || index >= static_cast<int>(file_vertex_of_handle_.size())) return -1;
    return file_vertex_of_handle_[index];
  }

  RawMesh raw_;                             //!< what the file contains
  std::vector<int> file_vertex_of_handle_;  //!< handle index -> file vertex
  int bad_face_ = -1;                       //!< first face with a missing vertex
  int bad_vertex_ = -1;                     //!< the missing vertex's number
};

//! OpenMesh's readers print to omerr/omlog; our messages replace theirs.
void silence_openmesh() {
  omerr().disable();
  omlog().disable();
}

void check_recorded_indices(const std::string& path, const RecordingImporter& importer) {
  if (importer.bad_face() < 0) return;
  throw InputError(path + ": face " + std::to_string(importer.bad_face()) + " refers to vertex " +
                   std::to_string(importer.bad_vertex()) +
                   ", which does not exist (expected a vertex number below " +
                   std::to_string(importer.raw().positions.size()) + ", counted from 0)");
}

// ---------------------------------------------------------------------------
// Cross-checks of OpenMesh's text readers, which skip what they cannot parse
// and still report success: an OBJ vertex line holding "nan" or a typo
// vanishes (renumbering every later vertex), an OBJ face with fewer than
// three distinct vertices vanishes, an ASCII STL facet with a bad number
// vanishes, and the STL reader merges a NaN corner into some other vertex.
// These scans name the offending line before the numbering can go wrong.

std::string read_whole_file(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>());
}

std::string format_number(double value) {
  std::ostringstream stream;
  stream.imbue(std::locale::classic());
  stream << value;
  return stream.str();
}

std::string format_point(const Vec3& p) {
  return "(" + format_number(p.x()) + ", " + format_number(p.y()) + ", " + format_number(p.z()) +
         ")";
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t begin = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > begin) words.push_back(line.substr(begin, i - begin));
  }
  return words;
}

//! Calls `visit(line_number, words)` for every line of `text`, counted from 1.
template <typename Visit>
void for_each_line(const std::string& text, Visit visit) {
  int number = 0;
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    visit(++number, split_words(std::string_view(text).substr(begin, end - begin)));
    begin = end + 1;
  }
}

//! Locale-independent and strict: the whole word must be the number.
bool parse_whole(std::string_view word, double& value) {
  if (word.size() > 1 && word[0] == '+' && word[1] != '-')
    word.remove_prefix(1);  // C's strtod allows it
  const char* end = word.data() + word.size();
  const auto result = std::from_chars(word.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

bool parse_whole(std::string_view word, long long& value) {
  const char* end = word.data() + word.size();
  const auto result = std::from_chars(word.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

std::string line_of(const std::string& path, int line) { return path + ":" + std::to_string(line); }

//! The three coordinates following words[0], checked to be finite numbers.
Vec3 parse_point(const std::string& path, int line, const std::vector<std::string_view>& words) {
  Vec3 point;
  for (int axis = 0; axis < 3; ++axis) {
    const std::size_t w = axis + 1;
    if (w >= words.size() || !parse_whole(words[w], point[axis])) {
      const std::string word = w < words.size() ? "'" + std::string(words[w]) + "'" : "nothing";
      throw InputError(line_of(path, line) + ": " + word +
                       " is not a number (expected x y z of a vertex)");
    }
  }
  return point;
}

void check_obj_face(const std::string& path, int line, const std::vector<std::string_view>& words,
                    int face, long long vertices_so_far, long long vertex_total) {
  const auto where = [&] { return line_of(path, line); };
  std::vector<long long> vertices;
  for (std::size_t w = 1; w < words.size(); ++w) {
    const std::string_view number = words[w].substr(0, words[w].find('/'));
    long long vertex = 0;
    if (!parse_whole(number, vertex) || vertex == 0) {
      throw InputError(where() + ": '" + std::string(words[w]) +
                       "' is not a vertex reference (expected a vertex number from 1, or a "
                       "negative one counting back)");
    }
    vertex = vertex > 0 ? vertex - 1 : vertices_so_far + vertex;
    if (vertex < 0 || vertex >= vertex_total) {
      throw InputError(where() + ": face " + std::to_string(face) + " refers to vertex " +
                       std::to_string(vertex) +
                       ", which does not exist (expected a vertex number below " +
                       std::to_string(vertex_total) + ", counted from 0)");
    }
    vertices.push_back(vertex);
  }
  std::sort(vertices.begin(), vertices.end());
  if (std::unique(vertices.begin(), vertices.end()) - vertices.begin() < 3) {
    throw InputError(where() + ": face " + std::to_string(face) +
                     " has fewer than three distinct vertices (expected a polygon)");
  }
}

void check_obj_text(const std::string& path, const RawMesh& raw) {
  const std::string text = read_whole_file(path);
  long long vertex_total = 0;
  for_each_line(text, [&](int, const std::vector<std::string_view>& words) {
    if (!words.empty() && words[0] == "v") ++vertex_total;
  });
  long long vertices = 0;
  int faces = 0;
  for_each_line(text, [&](int line, const std::vector<std::string_view>& words) {
    if (words.empty()) return;
    if (words[0] == "v") {
      const Vec3 point = parse_point(path, line, words);
      if (!point.allFinite()) {
        throw InputError(line_of(path, line) + ": vertex " + std::to_string(vertices) +
                         " has a non-finite coordinate " + format_point(point) +
                         " (expected finite numbers)");
      }
      ++vertices;
    } else if (words[0] == "f") {
      check_obj_face(path, line, words, faces++, vertices, vertex_total);
    }
  });
  if (static_cast<long long>(raw.positions.size()) != vertices ||
      static_cast<int>(raw.polygons.size()) != faces) {
    throw InputError(path + ": OpenMesh read " + std::to_string(raw.positions.size()) +
                     " vertices and " + std::to_string(raw.polygons.size()) +
                     " faces, the file has " + std::to_string(vertices) + " 'v' and " +
                     std::to_string(faces) + " 'f' lines (expected every line to be read)");
  }
}

//! The size test OpenMesh uses to tell binary STL from ASCII.
bool is_binary_stl(const std::string& bytes) {
  if (bytes.size() < 84) return false;
  std::uint32_t facets = 0;
  std::memcpy(&facets, bytes.data() + 80, sizeof(facets));
  return bytes.size() == 84 + 50 * static_cast<std::uint64_t>(facets);
}

void check_binary_stl(const std::string& path, const std::string& bytes) {
  const std::size_t facets = (bytes.size() - 84) / 50;
  for (std::size_t facet = 0; facet < facets; ++facet) {
    for (int corner = 0; corner < 3; ++corner) {
      float xyz[3];
      std::memcpy(xyz, bytes.data() + 84 + 50 * facet + 12 * (corner + 1), sizeof(xyz));
      const Vec3 point(xyz[0], xyz[1], xyz[2]);
      if (point.allFinite()) continue;
      throw InputError(path + ": facet " + std::to_string(facet) + " corner " +
                       std::to_string(corner) + " has a non-finite coordinate " +
                       format_point(point) + " (expected finite numbers)");
    }
  }
}

void check_ascii_stl(const std::string& path, const std::string& text, const RawMesh& raw) {
  int facets = 0;
  for_each_line(text, [&](int line, const std::vector<std::string_view>& words) {
    if (words.empty()) return;
    if (words[0] == "facet") ++facets;
    if (words[0] != "vertex") return;
    const Vec3 point = parse_point(path, line, words);
    if (!point.allFinite()) {
      throw InputError(line_of(path, line) + ": vertex has a non-finite coordinate " +
                       format_point(point) + " (expected finite numbers)");
    }
  });
  if (static_cast<int>(raw.polygons.size()) != facets) {
    throw InputError(path + ": OpenMesh read " + std::to_string(raw.polygons.size()) +
                     " facets, the file has " + std::to_string(facets) +
                     " (expected every facet to be read)");
  }
}

void check_stl_text(const std::string& path, const RawMesh& raw) {
  const std::string bytes = read_whole_file(path);
  if (is_binary_stl(bytes)) {
    check_binary_stl(path, bytes);
  } else {
    check_ascii_stl(path, bytes, raw);
  }
}

//! The non-blank lines of an OFF file.
struct DataLine {
  int number;                           //!< in the file, from 1
  std::vector<std::string_view> words;  //!< the line's words
};

std::vector<DataLine> off_data_lines(const std::string& text) {
  std::vector<DataLine> lines;
  for_each_line(text, [&lines](int number, std::vector<std::string_view> words) {
    if (!words.empty()) lines.push_back({number, std::move(words)});
  });
  return lines;
}

//! OpenMesh skips blank lines and the rest of a data line, but reads a
//! comment line as data and then invents numbers.
void check_not_comment(const std::string& path, const DataLine& line) {
  if (line.words[0][0] == '#') {
    throw InputError(line_of(path, line.number) +
                     ": comment line inside the OFF data (expected a vertex or face line; "
                     "comments may only end a line here)");
  }
}

//! Reads the three counts of an OFF header, on the line after "OFF" (where
//! OpenMesh expects them).
std::array<long long, 3> off_counts(const std::string& path, const std::vector<DataLine>& lines) {
  if (lines[0].words.size() != 1 || lines.size() < 2) {
    throw InputError(line_of(path, lines[0].number) +
                     ": bad OFF header (expected 'OFF' alone on its line, then the vertex, "
                     "face and edge counts)");
  }
  check_not_comment(path, lines[1]);
  const std::vector<std::string_view>& words = lines[1].words;
  std::array<long long, 3> counts{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (i >= words.size() || !parse_whole(words[i], counts[i]) || counts[i] < 0) {
      throw InputError(line_of(path, lines[1].number) +
                       ": bad OFF header (expected vertex, face and edge counts)");
    }
  }
  return counts;
}

void check_off_face(const std::string& path, const DataLine& line, long long face,
                    long long vertex_count) {
  check_not_comment(path, line);
  long long size = 0;
  if (!parse_whole(line.words[0], size) || size < 3 ||
      static_cast<long long>(line.words.size()) < size + 1) {
    throw InputError(line_of(path, line.number) + ": face " + std::to_string(face) +
                     " is malformed (expected a vertex count of at least 3, then that many "
                     "vertex numbers)");
  }
  for (long long k = 1; k <= size; ++k) {
    long long vertex = 0;
    if (!parse_whole(line.words[k], vertex) || vertex < 0 || vertex >= vertex_count) {
      throw InputError(line_of(path, line.number) + ": face " + std::to_string(face) +
                       " refers to vertex '" + std::string(line.words[k]) +
                       "', which does not exist (expected a vertex number below " +
                       std::to_string(vertex_count) + ", counted from 0)");
    }
  }
}

//! Only plain ASCII "OFF" is checked; its variants (COFF, NOFF, binary...)
//! are left to OpenMesh alone. A truncated file matters most: OpenMesh then
//! reads uninitialized vertex numbers and still succeeds.
void check_off_text(const std::string& path) {
  const std::string text = read_whole_file(path);  // the lines point into it
  const std::vector<DataLine> lines = off_data_lines(text);
  if (lines.empty() || lines[0].words[0] != "OFF") return;
  const std::array<long long, 3> counts = off_counts(path, lines);
  const std::size_t next = 2;
  const long long available = static_cast<long long>(lines.size() - next);
  if (available < counts[0] + counts[1]) {
    throw InputError(path + ": truncated: the header promises " + std::to_string(counts[0]) +
                     " vertices and " + std::to_string(counts[1]) + " faces, the file has " +
                     std::to_string(available) + " data lines (expected one line for each)");
  }
  for (long long v = 0; v < counts[0]; ++v) {
    const DataLine& line = lines[next + v];
    check_not_comment(path, line);
    std::vector<std::string_view> words = {"v"};  // parse_point reads from word 1
    words.insert(words.end(), line.words.begin(), line.words.end());
    const Vec3 point = parse_point(path, line.number, words);
    if (!point.allFinite()) {
      throw InputError(line_of(path, line.number) + ": vertex " + std::to_string(v) +
                       " has a non-finite coordinate " + format_point(point) +
                       " (expected finite numbers)");
    }
  }
  for (long long f = 0; f < counts[1]; ++f) {
    check_off_face(path, lines[next + counts[0] + f], f, counts[0]);
  }
}

RawMesh read_with_openmesh(const std::string& path, const std::string& extension) {
  // OpenMesh's OFF reader may read uninitialized memory on a truncated file,
  // so that file is checked before it is read.
  if (extension == ".off") check_off_text(path);
  silence_openmesh();
  OpenMeshPolyMesh mesh;
  RecordingImporter importer(mesh);
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::IOManager().read(path, importer, options)) {
    throw InputError(path + ": cannot read (expected a valid " + extension.substr(1) + " file)");
  }
  if (extension == ".obj") check_obj_text(path, importer.raw());
  if (extension == ".stl") check_stl_text(path, importer.raw());
  check_recorded_indices(path, importer);
  return importer.raw();
}

// ---------------------------------------------------------------------------
// tinygltf route

//! Image data is irrelevant to the solve; not decoding it keeps a texture in
//! an unsupported format from failing the whole load.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

//! tinygltf's messages are newline-separated; one message line reads better.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  std::string result;
  for (const char c : text) {
    if (c == '\r') continue;
    result += (c == '\n') ? std::string("; ") : std::string(1, c);
  }
  return result;
}

tinygltf::Model load_gltf(const std::string& path, bool binary) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  tinygltf::Model model;
  std::string error;
  std::string warning;
  const bool loaded = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                             : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  if (!loaded) {
    std::string reason = one_line(error.empty() ? warning : error);
    if (reason.empty()) reason = "malformed file";
    throw InputError(path + ": cannot read glTF: " + reason);
  }
  return model;
}

//! One accessor's elements, checked to lie inside their buffer.
struct AccessorView {
  const unsigned char* data = nullptr;  //!< first element
  std::size_t stride = 0;               //!< bytes from one element to the next
  std::size_t count = 0;                //!< number of elements
};

std::string accessor_name(int accessor, const std::string& role) {
  return "accessor " + std::to_string(accessor) + " (" + role + ")";
}

AccessorView view_accessor(const std::string& path, const tinygltf::Model& model,
                           int accessor_index, const std::string& role, std::size_t element_size) {
  const std::string name = path + ": " + accessor_name(accessor_index, role);
  if (accessor_index < 0 || accessor_index >= static_cast<int>(model.accessors.size())) {
    throw InputError(name + " does not exist (expected an accessor index below " +
                     std::to_string(model.accessors.size()) + ")");
  }
  const tinygltf::Accessor& accessor = model.accessors[accessor_index];
  if (accessor.sparse.isSparse) {
    throw InputError(name + " is sparse (expected a plain accessor)");
  }
  if (accessor.bufferView < 0 ||
      accessor.bufferView >= static_cast<int>(model.bufferViews.size())) {
    throw InputError(name + " has no buffer view (expected data in a buffer)");
  }
  const tinygltf::BufferView& view = model.bufferViews[accessor.bufferView];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size()) ||
      view.byteOffset > model.buffers[view.buffer].data.size() ||
      view.byteLength > model.buffers[view.buffer].data.size() - view.byteOffset) {
    throw InputError(path + ": buffer view " + std::to_string(accessor.bufferView) +
                     " lies outside its buffer (expected a range inside the buffer's data)");
  }
  AccessorView result;
  result.stride = view.byteStride != 0 ? view.byteStride : element_size;
  result.count = accessor.count;
  // Written so that no product or sum can overflow on absurd counts.
  const bool fits = accessor.count == 0 ||
                    (accessor.byteOffset <= view.byteLength &&
                     element_size <= view.byteLength - accessor.byteOffset &&
                     (accessor.count - 1) <=
                         (view.byteLength - accessor.byteOffset - element_size) / result.stride);
  if (!fits) {
    throw InputError(name + " has " + std::to_string(accessor.count) +
                     " elements, more than buffer view " + std::to_string(accessor.bufferView) +
                     " holds (expected elements inside the buffer view)");
  }
  result.data = model.buffers[view.buffer].data.data() + view.byteOffset + accessor.byteOffset;
  return result;
}

//! The first primitive of the first mesh that draws triangles.
const tinygltf::Primitive& triangle_primitive(const std::string& path,
                                              const tinygltf::Model& model) {
  if (model.meshes.empty()) {
    throw InputError(path + ": no mesh (expected at least one mesh with a TRIANGLES primitive)");
  }
  for (const tinygltf::Primitive& primitive : model.meshes[0].primitives) {
    if (primitive.mode == TINYGLTF_MODE_TRIANGLES || primitive.mode == -1) return primitive;
  }
  throw InputError(path + ": mesh 0 has no TRIANGLES primitive (expected mode 4)");
}

std::vector<Vec3> read_gltf_positions(const std::string& path, const tinygltf::Model& model,
                                      const tinygltf::Primitive& primitive) {
  const auto attribute = primitive.attributes.find("POSITION");
  if (attribute == primitive.attributes.end()) {
    throw InputError(path + ": mesh 0 has no POSITION attribute (expected vertex positions)");
  }
  const int index = attribute->second;
  if (index >= 0 && index < static_cast<int>(model.accessors.size())) {
    const tinygltf::Accessor& accessor = model.accessors[index];
    if (accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ||
        accessor.type != TINYGLTF_TYPE_VEC3) {
      throw InputError(path + ": " + accessor_name(index, "POSITION") +
                       " is not float VEC3 (expected componentType 5126 and type VEC3)");
    }
  }
  const AccessorView view = view_accessor(path, model, index, "POSITION", 3 * sizeof(float));
  std::vector<Vec3> positions(view.count);
  for (std::size_t i = 0; i < view.count; ++i) {
    float xyz[3];
    std::memcpy(xyz, view.data + i * view.stride, sizeof(xyz));  // unaligned, little-endian
    positions[i] = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  return positions;
}

std::size_t index_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return 4;
    default:
      return 0;
  }
}

std::uint32_t read_index(const unsigned char* bytes, std::size_t size) {
  std::uint32_t value = 0;
  for (std::size_t b = 0; b < size; ++b) value |= static_cast<std::uint32_t>(bytes[b]) << (8 * b);
  return value;
}

//! Indices of the primitive, or 0, 1, 2, ... when it has none.
std::vector<std::uint32_t> read_gltf_indices(const std::string& path, const tinygltf::Model& model,
                                             const tinygltf::Primitive& primitive,
                                             std::size_t vertex_count) {
  if (primitive.indices < 0) {
    if (vertex_count % 3 != 0) {
      throw InputError(path + ": mesh 0 has " + std::to_string(vertex_count) +
                       " unindexed vertices (expected a multiple of 3)");
    }
    std::vector<std::uint32_t> indices(vertex_count);
    std::iota(indices.begin(), indices.end(), 0u);
    return indices;
  }
  const int index = primitive.indices;
  std::size_t size = 0;
  if (index < static_cast<int>(model.accessors.size())) {
    const tinygltf::Accessor& accessor = model.accessors[index];
    size = index_size(accessor.componentType);
    if (size == 0 || accessor.type != TINYGLTF_TYPE_SCALAR) {
      throw InputError(path + ": " + accessor_name(index, "indices") +
                       " is not an unsigned SCALAR (expected unsigned byte, short or int)");
    }
  }
  const AccessorView view = view_accessor(path, model, index, "indices", size);
  if (view.count % 3 != 0) {
    throw InputError(path + ": " + accessor_name(index, "indices") + " has " +
                     std::to_string(view.count) + " elements (expected a multiple of 3)");
  }
  std::vector<std::uint32_t> indices(view.count);
  for (std::size_t i = 0; i < view.count; ++i) {
    indices[i] = read_index(view.data + i * view.stride, size);
    if (indices[i] >= vertex_count) {
      throw InputError(path + ": " + accessor_name(index, "indices") + " element " +
                       std::to_string(i) + " is " + std::to_string(indices[i]) +
                       " (expected a vertex number below " + std::to_string(vertex_count) + ")");
    }
  }
  return indices;
}

RawMesh read_with_tinygltf(const std::string& path, bool binary) {
  const tinygltf::Model model = load_gltf(path, binary);
  const tinygltf::Primitive& primitive = triangle_primitive(path, model);
  RawMesh raw;
  raw.positions = read_gltf_positions(path, model, primitive);
  const std::vector<std::uint32_t> indices =
      read_gltf_indices(path, model, primitive, raw.positions.size());
  raw.polygons.reserve(indices.size() / 3);
  for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
    raw.polygons.push_back({static_cast<int>(indices[i]), static_cast<int>(indices[i + 1]),
                            static_cast<int>(indices[i + 2])});
  }
  return raw;
}

// ---------------------------------------------------------------------------
// Triangulation and welding

void fan_triangulate(const std::string& path, const std::vector<std::vector<int>>& polygons,
                     int vertex_count, MeshFile& file) {
  for (std::size_t face = 0; face < polygons.size(); ++face) {
    const std::vector<int>& polygon = polygons[face];
    if (polygon.size() < 3) {
      throw InputError(path + ": face " + std::to_string(face) + " has " +
                       std::to_string(polygon.size()) + " vertices (expected at least 3)");
    }
    for (const int vertex : polygon) {
      if (vertex < 0 || vertex >= vertex_count) {
        throw InputError(path + ": face " + std::to_string(face) + " refers to vertex " +
                         std::to_string(vertex) +
                         ", which does not exist (expected a vertex number below " +
                         std::to_string(vertex_count) + ", counted from 0)");
      }
    }
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      file.file_triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
      file.source_face.push_back(static_cast<int>(face));
    }
  }
}

//! The bits of a position; +0.0 is added so that -0 and +0 weld together.
std::array<std::uint64_t, 3> position_key(const Vec3& position) {
  std::array<std::uint64_t, 3> key;
  for (int axis = 0; axis < 3; ++axis) {
    const double value = position[axis] + 0.0;
    std::memcpy(&key[axis], &value, sizeof(value));
  }
  return key;
}

//! welded_index by sorting (key, file number): deterministic, O(n log n), and
//! the first occurrence of each position represents its group.
void weld(MeshFile& file) {
  const int count = static_cast<int>(file.file_positions.size());
  std::vector<std::array<std::uint64_t, 3>> keys(count);
  for (int v = 0; v < count; ++v) keys[v] = position_key(file.file_positions[v]);
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&keys](int a, int b) { return keys[a] != keys[b] ? keys[a] < keys[b] : a < b; });
  std::vector<int> first_occurrence(count);
  for (int i = 0; i < count; ++i) {
    const bool starts_group = i == 0 || keys[order[i]] != keys[order[i - 1]];
    first_occurrence[order[i]] = starts_group ? order[i] : first_occurrence[order[i - 1]];
  }
  file.welded_index.assign(count, -1);
  file.mesh.positions.clear();
  for (int v = 0; v < count; ++v) {
    if (first_occurrence[v] == v) {
      file.welded_index[v] = file.mesh.vertex_count();
      file.mesh.positions.push_back(file.file_positions[v]);
    } else {
      file.welded_index[v] = file.welded_index[first_occurrence[v]];
    }
  }
  file.mesh.triangles.resize(file.file_triangles.size());
  for (std::size_t t = 0; t < file.file_triangles.size(); ++t) {
    for (int corner = 0; corner < 3; ++corner) {
      file.mesh.triangles[t][corner] = file.welded_index[file.file_triangles[t][corner]];
    }
  }
}

RawMesh read_raw(const std::string& path) {
  const std::string extension = lowercase_extension(path);
  const bool by_openmesh =
      extension == ".obj" || extension == ".off" || extension == ".ply" || extension == ".stl";
  const bool by_tinygltf = extension == ".gltf" || extension == ".glb";
  if (!by_openmesh && !by_tinygltf) {
    throw InputError(path + ": unsupported format '" + extension + "' (" + kExpectedFormats + ")");
  }
  check_readable(path);
  return by_openmesh ? read_with_openmesh(path, extension)
                     : read_with_tinygltf(path, extension == ".glb");
}

}  // namespace

MeshFile make_mesh_file(const std::string& path, std::vector<Vec3> positions,
                        const std::vector<std::vector<int>>& polygons) {
  MeshFile file;
  file.path = path;
  file.file_positions = std::move(positions);
  fan_triangulate(path, polygons, static_cast<int>(file.file_positions.size()), file);
  weld(file);
  return file;
}

MeshFile make_mesh_file(const std::string& path, const TriangleMesh& mesh) {
  std::vector<std::vector<int>> polygons;
  polygons.reserve(mesh.triangles.size());
  for (const Triangle& triangle : mesh.triangles) {
    polygons.emplace_back(triangle.begin(), triangle.end());
  }
  return make_mesh_file(path, mesh.positions, polygons);
}

MeshFile read_mesh(const std::string& path) {
  RawMesh raw = read_raw(path);
  if (raw.positions.empty() || raw.polygons.empty()) {
    throw InputError(path + ": empty mesh (expected at least one triangle)");
  }
  MeshFile file = make_mesh_file(path, std::move(raw.positions), raw.polygons);
  check_finite(file);
  return file;
}

}  // namespace shellmorph
