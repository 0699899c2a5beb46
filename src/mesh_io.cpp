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
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <locale>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "errors.h"
#include "gltf_accessor.h"
#include "source_asset.h"
#include "validation.h"

namespace shellmorph {
namespace {

const char* const kExpectedFormats = "expected .obj, .off, .ply, .stl, .gltf or .glb";

//! A file's own vertices and polygons, before triangulation and welding.
struct RawMesh {
  std::vector<Vec3> positions;             //!< in file order
  std::vector<std::vector<int>> polygons;  //!< file vertex numbers, file order
  std::shared_ptr<SourceAsset> asset;      //!< what else the file carries, or null
  //! OBJ with a split output layout: output vertex of each polygon corner.
  std::vector<std::vector<int>> corner_vertices;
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

//! OpenMesh's OBJ reader skips the lines it does not know, so binary data
//! would read as an empty mesh.
void check_is_text(const std::string& path, const std::string& text, const char* format) {
  int line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    if (c >= 0x20 || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') continue;
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02x", c);
    throw InputError(line_of(path, line) + ": binary data (byte " + byte + " at offset " +
                     std::to_string(i) + ") (expected " + format + " text)");
  }
}

//! How many 'v' and 'f' lines an OBJ file has.
struct ObjLineCounts {
  long long vertices = 0;
  int faces = 0;
};

//! Runs before OpenMesh reads the file: its reader asserts (aborts) on some
//! malformed face lines, e.g. "f /1 2 3".
ObjLineCounts check_obj_text(const std::string& path) {
  const std::string text = read_whole_file(path);
  check_is_text(path, text, "OBJ");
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
  return {vertices, faces};
}

void check_obj_counts(const std::string& path, const RawMesh& raw, const ObjLineCounts& lines) {
  if (static_cast<long long>(raw.positions.size()) != lines.vertices ||
      static_cast<int>(raw.polygons.size()) != lines.faces) {
    throw InputError(path + ": OpenMesh read " + std::to_string(raw.positions.size()) +
                     " vertices and " + std::to_string(raw.polygons.size()) +
                     " faces, the file has " + std::to_string(lines.vertices) + " 'v' and " +
                     std::to_string(lines.faces) + " 'f' lines (expected every line to be read)");
  }
}

// ---------------------------------------------------------------------------
// OBJ texture coordinates and normals per face corner. OpenMesh numbers
// vertices by `v` alone, so the `vt`/`vn` of each corner are read here, from
// the text; where the corners of one `v` differ, the output layout gets one
// vertex per distinct (v, vt, vn) (SourceAsset::file_vertex).

//! One face corner: 0-based v, vt and vn numbers, -1 where the corner has none.
using ObjCorner = std::array<long long, 3>;

struct ObjCorners {
  std::vector<std::array<float, 2>> uvs;      //!< `vt` lines, v flipped to glTF's top-left origin
  std::vector<Vec3> normals;                  //!< `vn` lines, as written
  std::vector<std::vector<ObjCorner>> faces;  //!< per `f` line
  bool has_materials = false;                 //!< an `mtllib` or `usemtl` line
};

//! `count` finite numbers following words[0]; the rest of the line is ignored.
std::vector<double> parse_numbers(const std::string& path, int line,
                                  const std::vector<std::string_view>& words, std::size_t count,
                                  const char* expected) {
  std::vector<double> numbers(count);
  for (std::size_t i = 0; i < count; ++i) {
    if (i + 1 >= words.size() || !parse_whole(words[i + 1], numbers[i]) ||
        !std::isfinite(numbers[i])) {
      const std::string word =
          i + 1 < words.size() ? "'" + std::string(words[i + 1]) + "'" : "nothing";
      throw InputError(line_of(path, line) + ": " + word + " is not a finite number (expected " +
                       expected + ")");
    }
  }
  return numbers;
}

//! The 0-based number of a `vt` or `vn` reference ("" -> -1), checked against
//! the file's `total` such lines; negative references count back from `so_far`.
long long obj_reference(const std::string& path, int line, std::string_view word,
                        std::string_view number, long long so_far, long long total,
                        const char* kind) {
  if (number.empty()) return -1;
  long long value = 0;
  if (!parse_whole(number, value) || value == 0) {
    throw InputError(line_of(path, line) + ": '" + std::string(word) + "' has a bad " + kind +
                     " reference (expected a number from 1, or a negative one counting back)");
  }
  value = value > 0 ? value - 1 : so_far + value;
  if (value < 0 || value >= total) {
    throw InputError(line_of(path, line) + ": '" + std::string(word) + "' refers to " + kind + " " +
                     std::to_string(value) + ", which does not exist (expected a number below " +
                     std::to_string(total) + ", counted from 0)");
  }
  return value;
}

ObjCorners read_obj_corners(const std::string& path) {
  const std::string text = read_whole_file(path);
  long long uv_total = 0, normal_total = 0;
  for_each_line(text, [&](int, const std::vector<std::string_view>& words) {
    if (words.empty()) return;
    uv_total += words[0] == "vt";
    normal_total += words[0] == "vn";
  });
  ObjCorners corners;
  long long vertices = 0;
  for_each_line(text, [&](int line, const std::vector<std::string_view>& words) {
    if (words.empty()) return;
    if (words[0] == "v") {
      ++vertices;
    } else if (words[0] == "vt") {
      const double u = parse_numbers(path, line, words, 1, "u [v [w]] of a texture coordinate")[0];
      const double v = words.size() > 2
                           ? parse_numbers(path, line, words, 2, "u v of a texture coordinate")[1]
                           : 0.0;
      corners.uvs.push_back({static_cast<float>(u), static_cast<float>(1.0 - v)});
    } else if (words[0] == "vn") {
      const std::vector<double> n = parse_numbers(path, line, words, 3, "x y z of a normal");
      corners.normals.emplace_back(n[0], n[1], n[2]);
    } else if (words[0] == "f") {
      std::vector<ObjCorner> face;
      for (std::size_t w = 1; w < words.size(); ++w) {
        const std::string_view word = words[w];
        const std::size_t first = word.find('/');
        const std::size_t second =
            first == std::string_view::npos ? first : word.find('/', first + 1);
        long long v = 0;
        parse_whole(word.substr(0, first), v);  // checked by check_obj_face
        v = v > 0 ? v - 1 : vertices + v;
        const std::string_view vt = first == std::string_view::npos
                                        ? std::string_view()
                                        : word.substr(first + 1, second - first - 1);
        const std::string_view vn =
            second == std::string_view::npos ? std::string_view() : word.substr(second + 1);
        face.push_back(
            {v,
             obj_reference(path, line, word, vt, static_cast<long long>(corners.uvs.size()),
                           uv_total, "texture coordinate"),
             obj_reference(path, line, word, vn, static_cast<long long>(corners.normals.size()),
                           normal_total, "normal")});
      }
      corners.faces.push_back(std::move(face));
    } else if (words[0] == "mtllib" || words[0] == "usemtl") {
      corners.has_materials = true;
    }
  });
  return corners;
}

//! Which (vt, vn) pairs each file vertex's corners carry, in order of first
//! occurrence; -1 for an attribute that is not kept.
std::vector<std::vector<std::pair<long long, long long>>> corner_kinds(const ObjCorners& corners,
                                                                       std::size_t vertex_count,
                                                                       bool keep_uv,
                                                                       bool keep_normal) {
  std::vector<std::vector<std::pair<long long, long long>>> kinds(vertex_count);
  for (const std::vector<ObjCorner>& face : corners.faces) {
    for (const ObjCorner& corner : face) {
      const std::pair<long long, long long> kind(keep_uv ? corner[1] : -1,
                                                 keep_normal ? corner[2] : -1);
      auto& list = kinds[corner[0]];
      if (std::find(list.begin(), list.end(), kind) == list.end()) list.push_back(kind);
    }
  }
  return kinds;
}

//! The output layout and attributes of an OBJ file with `vt` or `vn`. An
//! attribute is kept only if every face corner has it (glTF needs a value per
//! vertex); a file vertex whose corners all agree stays one vertex.
void add_obj_attributes(const std::string& path, RawMesh& raw) {
  const ObjCorners corners = read_obj_corners(path);
  auto asset = std::make_shared<SourceAsset>();
  if (corners.has_materials) asset->dropped.push_back("OBJ materials (mtllib/usemtl)");
  bool all_uv = !corners.uvs.empty(), all_normal = !corners.normals.empty();
  // The faces OpenMesh read must be the `f` lines, corner by corner.
  bool same_faces = corners.faces.size() == raw.polygons.size();
  for (std::size_t f = 0; same_faces && f < corners.faces.size(); ++f) {
    same_faces = corners.faces[f].size() == raw.polygons[f].size();
    for (std::size_t c = 0; same_faces && c < corners.faces[f].size(); ++c) {
      const ObjCorner& corner = corners.faces[f][c];
      same_faces = corner[0] == raw.polygons[f][c];
      all_uv = all_uv && corner[1] >= 0;
      all_normal = all_normal && corner[2] >= 0 && corners.normals[corner[2]].norm() > 0;
    }
  }
  if (!same_faces) all_uv = all_normal = false;
  if (!corners.uvs.empty() && !all_uv) asset->dropped.push_back("vt (not on every face corner)");
  if (!corners.normals.empty() && !all_normal) {
    asset->dropped.push_back("vn (not a non-zero normal on every face corner)");
  }
  if (!all_uv && !all_normal) {
    if (!asset->dropped.empty()) raw.asset = asset;
    return;
  }

  const auto kinds = corner_kinds(corners, raw.positions.size(), all_uv, all_normal);
  std::vector<int> first_output(raw.positions.size() + 1, 0);
  bool split = false;
  for (std::size_t v = 0; v < kinds.size(); ++v) {
    split = split || kinds[v].size() > 1;
    first_output[v + 1] =
        first_output[v] + static_cast<int>(std::max<std::size_t>(1, kinds[v].size()));
  }
  const int output_count = first_output.back();
  VertexAttribute uv{2, std::vector<float>(2 * output_count, 0.0f)};
  VertexAttribute normal{3, std::vector<float>(3 * output_count, 0.0f)};
  for (std::size_t v = 0; v < kinds.size(); ++v) {
    normal.values[3 * first_output[v] + 2] = 1.0f;  // +Z for a vertex no face uses
    for (std::size_t k = 0; k < kinds[v].size(); ++k) {
      const int o = first_output[v] + static_cast<int>(k);
      if (all_uv) {
        uv.values[2 * o] = corners.uvs[kinds[v][k].first][0];
        uv.values[2 * o + 1] = corners.uvs[kinds[v][k].first][1];
      }
      if (all_normal) {
        const Vec3 n = corners.normals[kinds[v][k].second].normalized();
        for (int axis = 0; axis < 3; ++axis)
          normal.values[3 * o + axis] = static_cast<float>(n[axis]);
      }
    }
  }
  if (all_uv) asset->attributes["TEXCOORD_0"] = std::move(uv);
  if (all_normal) asset->attributes["NORMAL"] = std::move(normal);
  if (split) {
    for (std::size_t v = 0; v < kinds.size(); ++v) {
      for (int o = first_output[v]; o < first_output[v + 1]; ++o) {
        asset->file_vertex.push_back(static_cast<int>(v));
      }
    }
    for (const std::vector<ObjCorner>& face : corners.faces) {
      std::vector<int> outputs;
      for (const ObjCorner& corner : face) {
        const auto& list = kinds[corner[0]];
        const std::pair<long long, long long> kind(all_uv ? corner[1] : -1,
                                                   all_normal ? corner[2] : -1);
        outputs.push_back(
            first_output[corner[0]] +
            static_cast<int>(std::find(list.begin(), list.end(), kind) - list.begin()));
      }
      raw.corner_vertices.push_back(std::move(outputs));
    }
  }
  raw.asset = asset;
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

//! Neither a whole binary STL nor text starting with "solid": OpenMesh reads
//! it as ASCII and finds nothing. Most often a binary STL cut short.
void check_stl_kind(const std::string& path, const std::string& bytes) {
  const std::size_t start = bytes.find_first_not_of(" \t\r\n");
  if (start == std::string::npos || bytes.compare(start, 5, "solid") == 0) return;
  if (bytes.size() < 84) {
    throw InputError(path + ": not an STL file (" + std::to_string(bytes.size()) +
                     " bytes; expected ASCII starting with 'solid', or binary: an 84-byte "
                     "header and 50 bytes per facet)");
  }
  std::uint32_t facets = 0;
  std::memcpy(&facets, bytes.data() + 80, sizeof(facets));
  throw InputError(path + ": truncated or malformed binary STL: the header announces " +
                   std::to_string(facets) + " facets, " +
                   std::to_string(84 + 50 * static_cast<std::uint64_t>(facets)) +
                   " bytes, the file has " + std::to_string(bytes.size()) +
                   " (expected 84 + 50 bytes per facet)");
}

void check_stl_text(const std::string& path, const RawMesh& raw) {
  const std::string bytes = read_whole_file(path);
  if (is_binary_stl(bytes)) {
    check_binary_stl(path, bytes);
  } else {
    check_stl_kind(path, bytes);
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

//! OpenMesh reads the faces as one stream of numbers: the rest of a face
//! line is skipped only after a COFF header (as the face's color). Anywhere
//! else, a word after the vertex numbers would be read as the next face's
//! vertex count (a negative one as four billion).
void check_off_face(const std::string& path, const DataLine& line, long long face,
                    long long vertex_count, bool rest_of_line_skipped) {
  check_not_comment(path, line);
  long long size = 0;
  if (!parse_whole(line.words[0], size) || size < 3 ||
      static_cast<long long>(line.words.size()) < size + 1) {
    throw InputError(line_of(path, line.number) + ": face " + std::to_string(face) +
                     " is malformed (expected a vertex count of at least 3, then that many "
                     "vertex numbers)");
  }
  if (!rest_of_line_skipped && static_cast<long long>(line.words.size()) > size + 1) {
    throw InputError(line_of(path, line.number) + ": face " + std::to_string(face) + " has '" +
                     std::string(line.words[size + 1].substr(0, 40)) + "' after its " +
                     std::to_string(size) +
                     " vertex numbers (expected nothing more on the line; face colors are "
                     "read only after a COFF header, and a comment cannot end a face line)");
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

//! What an ASCII OFF header word [ST][C][N]OFF announces, as OpenMesh reads
//! it (texture coordinates, colors, normals after x y z).
struct OffHeader {
  bool colors = false;   //!< C: OpenMesh then skips the rest of each face line
  bool normals = false;  //!< N: read from the stream after x y z
};

//! The header word's prefixes, or nothing for a word without the layout
//! checked below (OpenMesh refuses 4OFF and nOFF, other than three
//! coordinates).
std::optional<OffHeader> parse_off_header(std::string_view word) {
  OffHeader header;
  auto take = [&word](std::string_view prefix) {
    if (word.substr(0, prefix.size()) != prefix) return false;
    word.remove_prefix(prefix.size());
    return true;
  };
  take("ST");
  header.colors = take("C");
  header.normals = take("N");
  if (word != "OFF") return std::nullopt;
  return header;
}

//! ASCII OFF and its variants are checked before OpenMesh reads them. A
//! truncated file matters most: OpenMesh then reads uninitialized vertex
//! numbers and still succeeds. A header word it half understands ("OFFx")
//! makes it reserve memory for whatever numbers follow.
void check_off_text(const std::string& path) {
  const std::string text = read_whole_file(path);  // the lines point into it
  const std::vector<DataLine> lines = off_data_lines(text);
  if (lines.empty() || lines[0].words[0].find("OFF") == std::string_view::npos) return;
  const std::optional<OffHeader> header = parse_off_header(lines[0].words[0]);
  if (!header) {
    throw InputError(
        line_of(path, lines[0].number) + ": '" + std::string(lines[0].words[0].substr(0, 40)) +
        "' is not a supported OFF header (expected OFF, or with ST, C and N for texture "
        "coordinates, colors and normals, e.g. COFF or STCNOFF; vertices with other "
        "than three coordinates, 4OFF and nOFF, are not read)");
  }
  const std::array<long long, 3> counts = off_counts(path, lines);
  // A normal is read from the stream after x y z, before the rest of the line.
  const std::size_t vertex_words = header->normals ? 6 : 3;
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
    if (line.words.size() < vertex_words) {
      throw InputError(line_of(path, line.number) + ": vertex " + std::to_string(v) + " has " +
                       std::to_string(line.words.size()) + " numbers (expected " +
                       (vertex_words == 6 ? "x y z and a normal after an NOFF header" : "x y z") +
                       ")");
    }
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
    check_off_face(path, lines[next + counts[0] + f], f, counts[0], header->colors);
  }
}

//! The scalar types a PLY property may have.
bool is_ply_type(std::string_view word) {
  for (const std::string_view type :
       {"char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8",
        "int16", "uint16", "int32", "uint32", "float32", "float64"}) {
    if (word == type) return true;
  }
  return false;
}

//! A PLY element as its header declares it.
struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<bool> list_properties;  //!< per property: a list (length, then values)
};

//! One line of a PLY header, checked and recorded: OpenMesh's reader writes
//! through a null pointer on a property before any element, loops on an
//! unknown format, and allocates whatever an element count says.
void check_ply_header_line(const std::string& path, int line,
                           const std::vector<std::string_view>& words, std::size_t data_bytes,
                           std::vector<PlyElement>& elements, bool& ascii) {
  const std::string_view key = words[0];
  const auto fail = [&](const std::string& what) {
    throw InputError(line_of(path, line) + ": " + what);
  };
  if (key == "comment" || key == "obj_info") return;
  if (key == "format") {
    const bool known = words.size() == 3 && words[2] == "1.0" &&
                       (words[1] == "ascii" || words[1] == "binary_little_endian" ||
                        words[1] == "binary_big_endian");
    if (!known) {
      fail(
          "malformed format line (expected 'format ascii 1.0', 'format binary_little_endian "
          "1.0' or 'format binary_big_endian 1.0')");
    }
    ascii = words[1] == "ascii";
    return;
  }
  if (key == "property") {
    if (elements.empty()) fail("property before any element (expected 'element NAME COUNT' first)");
    const bool list =
        words.size() == 5 && words[1] == "list" && is_ply_type(words[2]) && is_ply_type(words[3]);
    if (!list && !(words.size() == 3 && is_ply_type(words[1]))) {
      fail(
          "malformed property line (expected 'property TYPE NAME' or 'property list TYPE "
          "TYPE NAME', TYPE one of char, uchar, short, ushort, int, uint, float, double, or "
          "int8 ... float64)");
    }
    elements.back().list_properties.push_back(list);
    return;
  }
  if (key != "element") {
    fail("'" + std::string(key.substr(0, 40)) +
         "' is not a PLY header keyword (expected element, property, comment or end_header)");
  }
  long long count = 0;
  if (words.size() != 3 || !parse_whole(words[2], count) || count < 0)
    fail("malformed element line (expected 'element NAME COUNT')");
  if (static_cast<unsigned long long>(count) > data_bytes) {
    fail("element " + std::string(words[1]) + " announces " + std::to_string(count) +
         " entries, the file has " + std::to_string(data_bytes) +
         " bytes after its header (expected at least one byte per entry; cut short?)");
  }
  elements.push_back({std::string(words[1]), count, {}});
}

//! One entry of an ASCII PLY element: a line with one number per property,
//! a list being its length and then that many numbers.
void check_ply_entry(const std::string& path, const DataLine& line, const PlyElement& element,
                     long long entry) {
  const auto fail = [&](const std::string& what) {
    throw InputError(line_of(path, line.number) + ": " + element.name + " " +
                     std::to_string(entry) + ": " + what);
  };
  std::size_t word = 0;
  for (const bool list : element.list_properties) {
    long long values = 1;
    if (list) {
      if (word >= line.words.size()) fail("too few numbers (expected one per property)");
      if (!parse_whole(line.words[word], values) || values < 0) {
        fail("'" + std::string(line.words[word].substr(0, 40)) +
             "' is not a list length (expected a whole number from 0)");
      }
      ++word;
    }
    for (long long k = 0; k < values; ++k, ++word) {
      double value = 0;
      if (word >= line.words.size()) fail("too few numbers (expected one per property)");
      if (!parse_whole(line.words[word], value))
        fail("'" + std::string(line.words[word].substr(0, 40)) + "' is not a number");
      // OpenMesh's reader cannot read "nan" or "inf" either: it stops there.
      if (!std::isfinite(value)) {
        fail("'" + std::string(line.words[word].substr(0, 40)) +
             "' is not a finite number (expected finite numbers)");
      }
    }
  }
  if (word != line.words.size()) {
    fail(std::to_string(line.words.size()) + " numbers, the header describes " +
         std::to_string(word) + " (expected one entry per line)");
  }
}

//! OpenMesh's ASCII PLY reader does not notice missing entries and, on a
//! word that is not a number (or is "nan" or "inf", which its stream does not
//! read), stops advancing and reads uninitialized memory: lists of millions
//! of entries, 23 GiB before the kernel killed it. Every entry is checked
//! first, one per line.
void check_ply_ascii_data(const std::string& path, const std::string& bytes, std::size_t data_start,
                          const std::vector<PlyElement>& elements) {
  const int header_lines =
      static_cast<int>(std::count(bytes.begin(), bytes.begin() + data_start, '\n')) + 1;
  std::vector<DataLine> lines = off_data_lines(bytes);
  std::size_t next = 0;
  while (next < lines.size() && lines[next].number <= header_lines) ++next;
  for (const PlyElement& element : elements) {
    for (long long entry = 0; entry < element.count; ++entry, ++next) {
      if (next >= lines.size()) {
        throw InputError(path + ": cannot read: truncated: element " + element.name +
                         " announces " + std::to_string(element.count) +
                         " entries, the file ends after " + std::to_string(entry) +
                         " (expected one line each)");
      }
      check_ply_entry(path, lines[next], element, entry);
    }
  }
}

//! OpenMesh's PLY reader trusts its header: without "end_header" (a file cut
//! inside its header) it loops forever. So the header is checked first, and
//! the data of an ASCII file.
void check_ply_header(const std::string& path) {
  const std::string bytes = read_whole_file(path);
  // OpenMesh skips leading white space and then leaks on some headers.
  if (bytes.compare(0, 3, "ply") != 0)
    throw InputError(path +
                     ": cannot read (expected a valid ply file): it does not start with 'ply'");
  // The line must be exactly "end_header": OpenMesh loops on "end_header\0...".
  std::size_t end = bytes.find("\nend_header\n");
  if (end == std::string::npos) end = bytes.find("\nend_header\r\n");
  if (end == std::string::npos) {
    throw InputError(path +
                     ": the PLY header has no 'end_header' line (expected a complete "
                     "header; the file may be cut short)");
  }
  const std::size_t data_start = bytes.find('\n', end + 1);
  const std::size_t data_bytes =
      data_start == std::string::npos ? 0 : bytes.size() - data_start - 1;
  std::vector<PlyElement> elements;
  bool ascii = false;
  bool format = false;
  for_each_line(bytes.substr(0, end), [&](int line, const std::vector<std::string_view>& words) {
    if (line == 1 && (words.size() != 1 || words[0] != "ply")) {
      throw InputError(line_of(path, line) +
                       ": the first line of a PLY file is 'ply' alone (expected 'ply')");
    }
    if (line > 1 && !words.empty()) {
      check_ply_header_line(path, line, words, data_bytes, elements, ascii);
      if (words[0] == "format") format = true;
    }
  });
  // OpenMesh loops on a header without a format line.
  if (!format) {
    throw InputError(path +
                     ": the PLY header has no format line (expected 'format ascii 1.0' or "
                     "'format binary_little_endian 1.0' before end_header)");
  }
  if (ascii) check_ply_ascii_data(path, bytes, data_start, elements);
}

RawMesh read_with_openmesh(const std::string& path, const std::string& extension) {
  // OpenMesh's OFF reader may read uninitialized memory on a truncated file,
  // so that file is checked before it is read.
  if (extension == ".off") check_off_text(path);
  if (extension == ".ply") check_ply_header(path);
  ObjLineCounts obj_lines;
  if (extension == ".obj") obj_lines = check_obj_text(path);
  silence_openmesh();
  OpenMeshPolyMesh mesh;
  RecordingImporter importer(mesh);
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::IOManager().read(path, importer, options)) {
    throw InputError(path + ": cannot read (expected a valid " + extension.substr(1) + " file)");
  }
  if (extension == ".obj") check_obj_counts(path, importer.raw(), obj_lines);
  if (extension == ".stl") check_stl_text(path, importer.raw());
  check_recorded_indices(path, importer);
  RawMesh raw = importer.raw();
  if (extension == ".obj") add_obj_attributes(path, raw);
  return raw;
}

// ---------------------------------------------------------------------------
// tinygltf route

//! Images are kept encoded, as the file has them, for the output to embed;
//! not decoding them keeps a texture in an unsupported format from failing
//! the whole load.
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  if (image->mimeType.empty() && size >= 4) {  // an external file: tell by its signature
    if (std::memcmp(bytes, "\x89PNG", 4) == 0) image->mimeType = "image/png";
    if (std::memcmp(bytes, "\xFF\xD8\xFF", 3) == 0) image->mimeType = "image/jpeg";
  }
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

//! " (the header says N bytes, the file has M)" for a GLB whose length field
//! disagrees with its size, the usual sign of a cut file; "" otherwise.
std::string glb_length_note(const std::string& path) {
  const std::string bytes = read_whole_file(path);
  if (bytes.size() < 12 || bytes.compare(0, 4, "glTF") != 0) return "";
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 8, sizeof(length));
  if (length == bytes.size()) return "";
  return " (the header says " + std::to_string(length) + " bytes, the file has " +
         std::to_string(bytes.size()) + ")";
}

tinygltf::Model load_gltf(const std::string& path, bool binary) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_encoded_image, nullptr);
  tinygltf::Model model;
  std::string error;
  std::string warning;
  const bool loaded = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                             : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  if (!loaded) {
    std::string reason = one_line(error.empty() ? warning : error);
    if (reason.empty()) reason = "malformed file";
    if (binary) reason += glb_length_note(path);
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

bool draws_triangles(const tinygltf::Primitive& primitive) {
  return primitive.mode == TINYGLTF_MODE_TRIANGLES || primitive.mode == -1;
}

std::string mode_name(int mode) {
  static const char* const kNames[] = {"POINTS",    "LINES",          "LINE_LOOP",   "LINE_STRIP",
                                       "TRIANGLES", "TRIANGLE_STRIP", "TRIANGLE_FAN"};
  if (mode == -1) return "TRIANGLES";
  return mode >= 0 && mode <= 6 ? kNames[mode] : "mode " + std::to_string(mode);
}

//! "mesh 0 \"body\" (primitives 0: TRIANGLES, 24 vertices; 1: LINES)", for
//! every mesh of the file, separated by "; ".
std::string list_meshes(const tinygltf::Model& model) {
  std::string list;
  for (std::size_t m = 0; m < model.meshes.size(); ++m) {
    const tinygltf::Mesh& mesh = model.meshes[m];
    list += (m == 0 ? "" : "; ") + std::string("mesh ") + std::to_string(m);
    if (!mesh.name.empty()) list += " \"" + mesh.name + "\"";
    list += " (" + std::to_string(mesh.primitives.size()) + " primitive" +
            (mesh.primitives.size() == 1 ? "" : "s");
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& primitive = mesh.primitives[p];
      list += (p == 0 ? ": " : ", ") + std::to_string(p) + " " + mode_name(primitive.mode);
      const auto position = primitive.attributes.find("POSITION");
      if (position != primitive.attributes.end() && position->second >= 0 &&
          position->second < static_cast<int>(model.accessors.size())) {
        list += " " + std::to_string(model.accessors[position->second].count) + " vertices";
      }
    }
    list += ")";
  }
  return list;
}

//! The mesh named (or numbered) by `selection`, or the only one.
int chosen_mesh(const std::string& path, const tinygltf::Model& model,
                const MeshSelection& selection) {
  if (model.meshes.empty()) {
    throw InputError(path + ": no mesh (expected at least one mesh with a TRIANGLES primitive)");
  }
  if (selection.mesh.empty()) {
    if (model.meshes.size() == 1) return 0;
    throw InputError(
        path + ": " + std::to_string(model.meshes.size()) +
        " meshes (expected one, or --mesh NAME or INDEX to choose): " + list_meshes(model));
  }
  for (std::size_t m = 0; m < model.meshes.size(); ++m) {
    if (model.meshes[m].name == selection.mesh) return static_cast<int>(m);
  }
  long long index = -1;
  if (parse_whole(selection.mesh, index) && index >= 0 &&
      index < static_cast<long long>(model.meshes.size())) {
    return static_cast<int>(index);
  }
  throw InputError(path + ": no mesh named or numbered '" + selection.mesh +
                   "' (expected one of: " + list_meshes(model) + ")");
}

//! Mesh and primitive numbers of the primitive to read.
struct PrimitiveChoice {
  int mesh = 0;
  int primitive = 0;
};

//! The primitive `selection` names, or the chosen mesh's only TRIANGLES one.
PrimitiveChoice choose_primitive(const std::string& path, const tinygltf::Model& model,
                                 const MeshSelection& selection) {
  PrimitiveChoice choice;
  choice.mesh = chosen_mesh(path, model, selection);
  const std::vector<tinygltf::Primitive>& primitives = model.meshes[choice.mesh].primitives;
  const std::string mesh = "mesh " + std::to_string(choice.mesh);
  if (selection.primitive >= 0) {
    if (selection.primitive >= static_cast<int>(primitives.size())) {
      throw InputError(path + ": " + mesh + " has no primitive " +
                       std::to_string(selection.primitive) +
                       " (expected one of: " + list_meshes(model) + ")");
    }
    if (!draws_triangles(primitives[selection.primitive])) {
      throw InputError(path + ": " + mesh + " primitive " + std::to_string(selection.primitive) +
                       " draws " + mode_name(primitives[selection.primitive].mode) +
                       " (expected TRIANGLES, mode 4)");
    }
    choice.primitive = selection.primitive;
    return choice;
  }
  std::vector<int> triangles;
  for (std::size_t p = 0; p < primitives.size(); ++p) {
    if (draws_triangles(primitives[p])) triangles.push_back(static_cast<int>(p));
  }
  if (triangles.empty()) {
    throw InputError(path + ": " + mesh + " has no TRIANGLES primitive (expected mode 4)");
  }
  if (triangles.size() > 1) {
    throw InputError(
        path + ": " + mesh + " has " + std::to_string(triangles.size()) +
        " TRIANGLES primitives (expected one, or --primitive N to choose): " + list_meshes(model));
  }
  choice.primitive = triangles.front();
  return choice;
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

//! Components of the attributes the output keeps, none for the others.
std::vector<int> kept_components(const std::string& name) {
  if (name == "NORMAL") return {3};
  if (name == "TANGENT") return {4};
  if (name.rfind("TEXCOORD_", 0) == 0) return {2};
  if (name.rfind("COLOR_", 0) == 0) return {3, 4};
  return {};
}

std::string expected_types(const std::string& name) {
  std::string types;
  for (const int components : kept_components(name)) {
    types += (types.empty() ? "VEC" : " or VEC") + std::to_string(components);
  }
  return types;
}

//! NORMAL, TANGENT, TEXCOORD_n and COLOR_n of the primitive, decoded to
//! floats; the names of other attributes go to `asset.dropped`.
void read_gltf_attributes(const std::string& path, const tinygltf::Model& model,
                          const tinygltf::Primitive& primitive, std::size_t vertex_count,
                          SourceAsset& asset) {
  for (const auto& [name, index] : primitive.attributes) {
    if (name == "POSITION") continue;
    const std::vector<int> components = kept_components(name);
    if (components.empty()) {
      asset.dropped.push_back(name);
      continue;
    }
    const std::vector<double> values = decode_accessor(model, index, path, name);
    const int type = model.accessors[index].type;
    if (std::find(components.begin(), components.end(), component_count(type)) ==
        components.end()) {
      throw InputError(path + ": " + accessor_name(index, name) + " is " + type_name(type) +
                       " (expected " + expected_types(name) + ")");
    }
    if (model.accessors[index].count != vertex_count) {
      throw InputError(path + ": " + accessor_name(index, name) + " has " +
                       std::to_string(model.accessors[index].count) + " elements (expected " +
                       std::to_string(vertex_count) + ", one per POSITION)");
    }
    VertexAttribute attribute;
    attribute.components = component_count(type);
    attribute.values.reserve(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      attribute.values.push_back(static_cast<float>(values[i]));
      if (!std::isfinite(attribute.values.back())) {
        throw InputError(path + ": " + accessor_name(index, name) + " element " +
                         std::to_string(i / attribute.components) +
                         " is not finite (expected finite numbers)");
      }
    }
    asset.attributes[name] = std::move(attribute);
  }
}

//! The nodes from a scene root down to the first node that draws `mesh`,
//! with only their names, transforms and extras.
std::vector<tinygltf::Node> node_path(const tinygltf::Model& model, int mesh, SourceAsset& asset) {
  const int count = static_cast<int>(model.nodes.size());
  std::vector<int> parent(count, -1);
  for (int n = 0; n < count; ++n) {
    for (const int child : model.nodes[n].children) {
      if (child >= 0 && child < count && parent[child] < 0) parent[child] = n;
    }
  }
  int node = 0;
  while (node < count && model.nodes[node].mesh != mesh) ++node;
  if (node == count) return {};
  if (model.nodes[node].skin >= 0)
    asset.dropped.push_back("skin " + std::to_string(model.nodes[node].skin));
  std::vector<tinygltf::Node> path;
  for (int step = 0; node >= 0 && step < count; node = parent[node], ++step) {
    const tinygltf::Node& source = model.nodes[node];
    tinygltf::Node copy;
    copy.name = source.name;
    copy.matrix = source.matrix;
    copy.rotation = source.rotation;
    copy.scale = source.scale;
    copy.translation = source.translation;
    copy.extras = source.extras;
    path.insert(path.begin(), copy);
  }
  return path;
}

//! Extension names used by `value` (an extension's own data) at any depth.
void collect_nested_extensions(const tinygltf::Value& value, std::set<std::string>& names) {
  if (value.IsArray()) {
    for (std::size_t i = 0; i < value.ArrayLen(); ++i)
      collect_nested_extensions(value.Get(static_cast<int>(i)), names);
  } else if (value.IsObject()) {
    for (const std::string& key : value.Keys()) {
      const tinygltf::Value& child = value.Get(key);
      if (key == "extensions" && child.IsObject()) {
        for (const std::string& name : child.Keys()) names.insert(name);
      }
      collect_nested_extensions(child, names);
    }
  }
}

void collect_extensions(const tinygltf::ExtensionMap& extensions, std::set<std::string>& names) {
  for (const auto& [name, value] : extensions) {
    names.insert(name);
    collect_nested_extensions(value, names);
  }
}

//! Materials, textures, samplers and images of the source, and the
//! extensions they use.
tinygltf::Model material_part(const tinygltf::Model& model) {
  tinygltf::Model part;
  part.materials = model.materials;
  part.textures = model.textures;
  part.samplers = model.samplers;
  part.asset.copyright = model.asset.copyright;
  part.images = model.images;
  std::set<std::string> used;
  for (const tinygltf::Material& m : part.materials) {
    for (const tinygltf::ExtensionMap* extensions :
         {&m.extensions, &m.pbrMetallicRoughness.extensions,
          &m.pbrMetallicRoughness.baseColorTexture.extensions,
          &m.pbrMetallicRoughness.metallicRoughnessTexture.extensions, &m.normalTexture.extensions,
          &m.occlusionTexture.extensions, &m.emissiveTexture.extensions}) {
      collect_extensions(*extensions, used);
    }
  }
  for (const tinygltf::Texture& t : part.textures) collect_extensions(t.extensions, used);
  for (const tinygltf::Sampler& t : part.samplers) collect_extensions(t.extensions, used);
  for (const tinygltf::Image& t : part.images) collect_extensions(t.extensions, used);
  for (const std::string& name : model.extensionsUsed) {
    if (used.count(name) != 0) part.extensionsUsed.push_back(name);
  }
  for (const std::string& name : model.extensionsRequired) {
    if (used.count(name) != 0) part.extensionsRequired.push_back(name);
  }
  return part;
}

std::shared_ptr<SourceAsset> gltf_asset(const std::string& path, const tinygltf::Model& model,
                                        const PrimitiveChoice& choice, std::size_t vertex_count) {
  auto asset = std::make_shared<SourceAsset>();
  const tinygltf::Mesh& mesh = model.meshes[choice.mesh];
  const tinygltf::Primitive& primitive = mesh.primitives[choice.primitive];
  read_gltf_attributes(path, model, primitive, vertex_count, *asset);
  if (!primitive.targets.empty()) {
    asset->dropped.push_back("the source's " + std::to_string(primitive.targets.size()) +
                             " morph targets");
  }
  for (const auto& extension : primitive.extensions) {
    asset->dropped.push_back("primitive extension " + extension.first);
  }
  asset->mesh_name = mesh.name;
  asset->node_path = node_path(model, choice.mesh, *asset);
  asset->materials = material_part(model);
  asset->material =
      primitive.material >= 0 && primitive.material < static_cast<int>(model.materials.size())
          ? primitive.material
          : -1;
  return asset;
}

RawMesh read_with_tinygltf(const std::string& path, bool binary, const MeshSelection& selection) {
  const tinygltf::Model model = load_gltf(path, binary);
  const PrimitiveChoice choice = choose_primitive(path, model, selection);
  const tinygltf::Primitive& primitive = model.meshes[choice.mesh].primitives[choice.primitive];
  RawMesh raw;
  raw.positions = read_gltf_positions(path, model, primitive);
  const std::vector<std::uint32_t> indices =
      read_gltf_indices(path, model, primitive, raw.positions.size());
  raw.polygons.reserve(indices.size() / 3);
  for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
    raw.polygons.push_back({static_cast<int>(indices[i]), static_cast<int>(indices[i + 1]),
                            static_cast<int>(indices[i + 2])});
  }
  raw.asset = gltf_asset(path, model, choice, raw.positions.size());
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

RawMesh read_raw(const std::string& path, const MeshSelection& selection) {
  const std::string extension = lowercase_extension(path);
  const bool by_openmesh =
      extension == ".obj" || extension == ".off" || extension == ".ply" || extension == ".stl";
  const bool by_tinygltf = extension == ".gltf" || extension == ".glb";
  if (!by_openmesh && !by_tinygltf) {
    throw InputError(path + ": unsupported format '" + extension + "' (" + kExpectedFormats + ")");
  }
  check_readable(path);
  return by_openmesh ? read_with_openmesh(path, extension)
                     : read_with_tinygltf(path, extension == ".glb", selection);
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

MeshFile read_mesh(const std::string& path, const MeshSelection& selection) {
  RawMesh raw = read_raw(path, selection);
  if (raw.positions.empty() || raw.polygons.empty()) {
    throw InputError(path + ": empty mesh (expected at least one triangle)");
  }
  MeshFile file = make_mesh_file(path, std::move(raw.positions), raw.polygons);
  if (raw.asset && !raw.corner_vertices.empty()) {
    // The same fan as the file's own triangles, so the two stay parallel.
    for (const std::vector<int>& corners : raw.corner_vertices) {
      for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
        raw.asset->triangles.push_back({corners[0], corners[k], corners[k + 1]});
      }
    }
  }
  file.asset = raw.asset;
  check_finite(file);
  return file;
}

std::string unkept_warning(const MeshFile& file) {
  if (!file.asset || file.asset->dropped.empty()) return "";
  std::string list;
  for (const std::string& what : file.asset->dropped) list += (list.empty() ? "" : ", ") + what;
  return "warning: " + file.path + ": not kept in the output: " + list;
}

}  // namespace shellmorph
