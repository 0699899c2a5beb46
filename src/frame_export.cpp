#include "frame_export.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>

#include "atomic_file.h"
#include "errors.h"
#include "gltf_writer.h"
#include "output_layout.h"
#include "source_asset.h"

namespace shellmorph {
namespace {

//! Shortest text that reads back as the same double (finite values only).
void put_number(std::string& text, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value + 0.0);  // no "-0"
  text.append(buffer, result.ptr);
}

//! One line: `tag` (if any) and the numbers, separated by spaces.
void put_vector(std::string& text, const char* tag, const double* values, int count) {
  text += tag;
  for (int i = 0; i < count; ++i) {
    if (i > 0 || *tag != '\0') text += ' ';
    put_number(text, values[i]);
  }
  text += '\n';
}

std::string frame_header(int frame, int frame_count, const std::string& source) {
  char line[96];
  std::snprintf(line, sizeof(line), "frame %d of %d (t = %.17g), ", frame, frame_count - 1,
                frame_count > 1 ? static_cast<double>(frame) / (frame_count - 1) : 0.0);
  return "shellmorph " SHELLMORPH_VERSION " " + std::string(line) + "vertices of " + source;
}

std::string obj_text(const MeshFile& source, const OutputLayout& layout,
                     const ShadingModel& shading, const std::vector<Vec3>& welded,
                     const std::string& header) {
  std::string text = "# " + header + "\n";
  for (const int w : source.welded_index) put_vector(text, "v", welded[w].data(), 3);
  const VertexAttribute* uv = nullptr;
  if (source.asset) {
    const auto found = source.asset->attributes.find("TEXCOORD_0");
    if (found != source.asset->attributes.end() && found->second.components == 2)
      uv = &found->second;
  }
  if (uv != nullptr) {
    for (int v = 0; v < layout.vertex_count(); ++v) {
      const double st[2] = {uv->values[2 * v], 1.0 - uv->values[2 * v + 1]};
      put_vector(text, "vt", st, 2);
    }
  }
  const Shading normals = shading.frame(output_positions(layout, welded));
  for (const Vec3& n : normals.normals) put_vector(text, "vn", n.data(), 3);
  for (size_t t = 0; t < layout.triangles.size(); ++t) {
    text += 'f';
    for (const int o : layout.triangles[t]) {
      const std::string corner = std::to_string(o + 1);
      text +=
          ' ' + std::to_string(layout.file_vertex[o] + 1) + '/' + (uv ? corner : "") + '/' + corner;
    }
    text += '\n';
  }
  return text;
}

std::string ply_text(const MeshFile& source, const std::vector<Vec3>& welded,
                     const std::string& header) {
  std::string text = "ply\nformat ascii 1.0\ncomment " + header + "\nelement vertex " +
                     std::to_string(source.file_positions.size()) +
                     "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                     std::to_string(source.file_triangles.size()) +
                     "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const int w : source.welded_index) put_vector(text, "", welded[w].data(), 3);
  for (const Triangle& t : source.file_triangles) {
    text += "3 " + std::to_string(t[0]) + ' ' + std::to_string(t[1]) + ' ' + std::to_string(t[2]) +
            '\n';
  }
  return text;
}

//! OFF: the file's vertices and triangles. No comment: many readers (ours
//! too) take none inside the data.
std::string off_text(const MeshFile& source, const std::vector<Vec3>& welded) {
  std::string text = "OFF\n" + std::to_string(source.file_positions.size()) + ' ' +
                     std::to_string(source.file_triangles.size()) + " 0\n";
  for (const int w : source.welded_index) put_vector(text, "", welded[w].data(), 3);
  for (const Triangle& t : source.file_triangles) {
    text += "3 " + std::to_string(t[0]) + ' ' + std::to_string(t[1]) + ' ' + std::to_string(t[2]) +
            '\n';
  }
  return text;
}

void check_frames(const std::string& dir, const MeshFile& source,
                  const std::vector<std::vector<Vec3>>& frames) {
  for (size_t k = 0; k < frames.size(); ++k) {
    if (frames[k].size() != static_cast<size_t>(source.mesh.vertex_count())) {
      throw OutputError(dir + ": frame " + std::to_string(k) + " has " +
                        std::to_string(frames[k].size()) + " vertices (expected " +
                        std::to_string(source.mesh.vertex_count()) + ", as the welded mesh of " +
                        source.path + ")");
    }
    for (size_t v = 0; v < frames[k].size(); ++v) {
      if (!frames[k][v].allFinite()) {
        throw OutputError(dir + ": frame " + std::to_string(k) + " vertex " + std::to_string(v) +
                          " is not finite (expected finite coordinates)");
      }
    }
  }
}

}  // namespace

FrameFormat parse_frame_format(const std::string& text) {
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "obj") return FrameFormat::kObj;
  if (lower == "ply") return FrameFormat::kPly;
  throw UsageError("--frames-format: '" + text + "' is not a format (expected obj or ply)");
}

std::string frame_path(const std::string& dir, int frame, FrameFormat format) {
  char name[32];
  std::snprintf(name, sizeof(name), "frame_%04d.%s", frame,
                format == FrameFormat::kObj ? "obj" : "ply");
  return (std::filesystem::path(dir) / name).string();
}

std::vector<std::string> write_frame_meshes(const std::string& dir, const MeshFile& source,
                                            const std::vector<std::vector<Vec3>>& frames,
                                            FrameFormat format) {
  check_frames(dir, source, frames);
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    throw OutputError(dir + ": cannot create the frames directory (" +
                      (error ? error.message() : std::string("not a directory")) + ")");
  }
  const OutputLayout layout = output_layout(source);
  const ShadingModel shading(source, layout);
  const int frame_count = static_cast<int>(frames.size());
  std::vector<std::string> paths;
  for (int k = 0; k < frame_count; ++k) {
    const std::string path = frame_path(dir, k, format);
    const std::string header = frame_header(k, frame_count, source.path);
    const std::string text = format == FrameFormat::kObj
                                 ? obj_text(source, layout, shading, frames[k], header)
                                 : ply_text(source, frames[k], header);
    write_file_atomically(path, [&](std::ostream& stream) { stream << text; });
    paths.push_back(path);
  }
  return paths;
}

std::string mesh_format_of(const std::string& path) {
  const std::string extension = std::filesystem::path(path).extension().string();
  std::string lower = extension;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* known : {".obj", ".ply", ".off", ".gltf", ".glb"})
    if (lower == known) return lower.substr(1);
  throw UsageError(path + ": unknown output format '" + extension +
                   "' (expected .obj, .ply, .off, .gltf or .glb)");
}

void write_mesh_file(const std::string& path, const MeshFile& source,
                     const std::vector<Vec3>& positions, const std::string& comment) {
  const std::string format = mesh_format_of(path);
  if (format == "gltf" || format == "glb") {
    write_gltf_mesh(path, source, positions);
    return;
  }
  check_frames(path, source, {positions});
  const std::string header = "shellmorph " SHELLMORPH_VERSION " " + comment;
  std::string text;
  if (format == "obj") {
    const OutputLayout layout = output_layout(source);
    text = obj_text(source, layout, ShadingModel(source, layout), positions, header);
  } else if (format == "ply") {
    text = ply_text(source, positions, header);
  } else {
    text = off_text(source, positions);
  }
  write_file_atomically(path, [&](std::ostream& stream) { stream << text; });
}

}  // namespace shellmorph
