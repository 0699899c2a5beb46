#include "gltf_writer.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "errors.h"

namespace shellmorph {
namespace {

enum class GltfFormat { kBinary, kJson };

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

GltfFormat format_of(const std::string& path) {
  const std::string lower = lowercase(path);
  if (ends_with(lower, ".glb")) return GltfFormat::kBinary;
  if (ends_with(lower, ".gltf")) return GltfFormat::kJson;
  throw OutputError(path +
                    ": unknown output format (expected a file name ending in .glb or .gltf)");
}

//! The file name without directory and extension, to name the node and mesh.
std::string stem_of(const std::string& path) {
  const std::string::size_type slash = path.rfind('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::string::size_type dot = name.rfind('.');
  if (dot != std::string::npos && dot > 0) name.erase(dot);
  return name.empty() ? "shellmorph" : name;
}

std::string target_name(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "frame_%04d", frame);
  return name;
}

bool is_finite(const Vec3& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

// ---------------------------------------------------------------------------
// Checks: everything is checked before the output file is touched.

void check_source(const std::string& path, const MeshFile& source) {
  const std::string prefix = path + ": source " + source.path;
  const size_t vertex_count = source.file_positions.size();
  if (vertex_count == 0 || source.file_triangles.empty()) {
    throw OutputError(prefix + " has no triangles (expected a non-empty mesh)");
  }
  if (vertex_count > std::numeric_limits<std::uint32_t>::max() - 1) {
    throw OutputError(prefix + " has too many vertices (expected fewer than 2^32 - 1)");
  }
  if (source.welded_index.size() != vertex_count) {
    throw OutputError(prefix + " has " + std::to_string(vertex_count) + " vertices but " +
                      std::to_string(source.welded_index.size()) +
                      " welded indices (expected one per vertex)");
  }
  for (size_t v = 0; v < vertex_count; ++v) {
    const int welded = source.welded_index[v];
    if (welded < 0 || welded >= source.mesh.vertex_count()) {
      throw OutputError(prefix + " vertex " + std::to_string(v) + " maps to welded vertex " +
                        std::to_string(welded) + " (expected 0.." +
                        std::to_string(source.mesh.vertex_count() - 1) + ")");
    }
    if (!is_finite(source.file_positions[v])) {
      throw OutputError(prefix + " vertex " + std::to_string(v) +
                        " is not finite (expected finite coordinates)");
    }
  }
  for (size_t t = 0; t < source.file_triangles.size(); ++t) {
    for (const int corner : source.file_triangles[t]) {
      if (corner < 0 || static_cast<size_t>(corner) >= vertex_count) {
        throw OutputError(prefix + " triangle " + std::to_string(t) + " has vertex " +
                          std::to_string(corner) + " (expected 0.." +
                          std::to_string(vertex_count - 1) + ")");
      }
    }
  }
}

void check_frames(const std::string& path, const MeshFile& source,
                  const std::vector<std::vector<Vec3>>& frames) {
  const int frame_count = static_cast<int>(frames.size());
  if (frame_count < 2) {
    throw OutputError(path + ": " + std::to_string(frame_count) +
                      " frame(s) to write (expected at least 2: the source and the target)");
  }
  if (frame_count - 1 > kMaxMorphTargets) {
    throw OutputError(path + ": " + std::to_string(frame_count) + " frames need " +
                      std::to_string(frame_count - 1) + " morph targets (expected at most " +
                      std::to_string(kMaxMorphTargets) +
                      ", the limit of common viewers such as Filament, Bevy and WebGL2: "
                      "--frames must be at most " +
                      std::to_string(kMaxMorphTargets + 1) + ")");
  }
  const size_t vertex_count = static_cast<size_t>(source.mesh.vertex_count());
  for (int k = 0; k < frame_count; ++k) {
    if (frames[k].size() != vertex_count) {
      throw OutputError(path + ": frame " + std::to_string(k) + " has " +
                        std::to_string(frames[k].size()) + " vertices (expected " +
                        std::to_string(vertex_count) + ", as the welded mesh of " + source.path +
                        ")");
    }
    for (size_t v = 0; v < vertex_count; ++v) {
      if (!is_finite(frames[k][v])) {
        throw OutputError(path + ": frame " + std::to_string(k) + " vertex " + std::to_string(v) +
                          " is not finite (expected finite coordinates)");
      }
    }
  }
}

void check_options(const std::string& path, const GltfAnimationOptions& options) {
  if (!(options.fps > 0) || !std::isfinite(options.fps)) {
    throw OutputError(path + ": frame rate " + std::to_string(options.fps) +
                      " (expected a positive, finite number of frames per second)");
  }
}

// ---------------------------------------------------------------------------
// Geometry in the file's vertex layout.

//! Frame positions of the welded vertices, copied to every file vertex.
std::vector<Vec3> in_file_layout(const MeshFile& source, const std::vector<Vec3>& welded) {
  std::vector<Vec3> positions(source.welded_index.size());
  for (size_t v = 0; v < positions.size(); ++v) positions[v] = welded[source.welded_index[v]];
  return positions;
}

//! Area-weighted vertex normals: each triangle adds its unnormalized cross
//! product (twice its area times its unit normal) to its three corners. Where
//! the sum vanishes or overflows, `fallback[v]` is used.
std::vector<Vec3> vertex_normals(const std::vector<Vec3>& positions,
                                 const std::vector<Triangle>& triangles,
                                 const std::vector<Vec3>& fallback) {
  std::vector<Vec3> normals(positions.size(), Vec3::Zero());
  for (const Triangle& t : triangles) {
    const Vec3 area_normal =
        (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    for (const int corner : t) normals[corner] += area_normal;
  }
  for (size_t v = 0; v < normals.size(); ++v) {
    const double length = normals[v].norm();
    normals[v] = (length > 0 && std::isfinite(length)) ? Vec3(normals[v] / length) : fallback[v];
  }
  return normals;
}

//! Flattens to x, y, z floats; throws if a value does not fit a float.
std::vector<float> to_floats(const std::vector<Vec3>& vectors, const std::string& path,
                             const std::string& what) {
  std::vector<float> values;
  values.reserve(3 * vectors.size());
  for (size_t v = 0; v < vectors.size(); ++v) {
    for (int axis = 0; axis < 3; ++axis) {
      const float value = static_cast<float>(vectors[v][axis]);
      if (!std::isfinite(value)) {
        throw OutputError(path + ": " + what + " vertex " + std::to_string(v) +
                          " exceeds the float range (expected coordinates below 3.4e38)");
      }
      values.push_back(value);
    }
  }
  return values;
}

std::vector<Vec3> differences(const std::vector<Vec3>& to, const std::vector<Vec3>& from) {
  std::vector<Vec3> result(to.size());
  for (size_t v = 0; v < to.size(); ++v) result[v] = to[v] - from[v];
  return result;
}

// ---------------------------------------------------------------------------
// Buffer, buffer views and accessors. One buffer; one view per accessor.

//! Appends `bytes` to the buffer, 4-byte aligned, as a new buffer view.
//! `target` is the GPU binding (vertex or index data) or 0 for none.
int append_buffer_view(tinygltf::Model& model, const void* bytes, size_t byte_length, int target) {
  std::vector<unsigned char>& data = model.buffers.front().data;
  data.resize((data.size() + 3) / 4 * 4, 0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = byte_length;
  view.target = target;
  const unsigned char* begin = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), begin, begin + byte_length);
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

//! Adds a float accessor of `type` (TINYGLTF_TYPE_SCALAR or _VEC3) over the
//! flat `values`, with exact per-component min/max when asked.
int append_float_accessor(tinygltf::Model& model, const std::vector<float>& values, int type,
                          int target, bool with_bounds) {
  const int components = type == TINYGLTF_TYPE_VEC3 ? 3 : 1;
  tinygltf::Accessor accessor;
  accessor.bufferView =
      append_buffer_view(model, values.data(), values.size() * sizeof(float), target);
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = type;
  accessor.count = values.size() / components;
  if (with_bounds) {
    // The float values themselves, widened: exact, and printed round-trip.
    accessor.minValues.assign(components, std::numeric_limits<double>::infinity());
    accessor.maxValues.assign(components, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < values.size(); ++i) {
      double& low = accessor.minValues[i % components];
      double& high = accessor.maxValues[i % components];
      low = std::min(low, static_cast<double>(values[i]));
      high = std::max(high, static_cast<double>(values[i]));
    }
  }
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

//! UNSIGNED_SHORT when every index fits below the primitive-restart value
//! 65535, else UNSIGNED_INT.
int append_index_accessor(tinygltf::Model& model, const std::vector<Triangle>& triangles,
                          size_t vertex_count) {
  tinygltf::Accessor accessor;
  accessor.type = TINYGLTF_TYPE_SCALAR;
  accessor.count = 3 * triangles.size();
  if (vertex_count <= 65535) {
    std::vector<std::uint16_t> indices;
    for (const Triangle& t : triangles) {
      for (const int corner : t) indices.push_back(static_cast<std::uint16_t>(corner));
    }
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    accessor.bufferView = append_buffer_view(model, indices.data(), indices.size() * 2,
                                             TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  } else {
    std::vector<std::uint32_t> indices;
    for (const Triangle& t : triangles) {
      for (const int corner : t) indices.push_back(static_cast<std::uint32_t>(corner));
    }
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    accessor.bufferView = append_buffer_view(model, indices.data(), indices.size() * 4,
                                             TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

// ---------------------------------------------------------------------------
// The mesh: base primitive, morph targets, names.

//! The base primitive: the source in its file layout, with its normals.
tinygltf::Primitive base_primitive(tinygltf::Model& model, const std::string& path,
                                   const MeshFile& source, const std::vector<Vec3>& base_normals) {
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;  // tinygltf would write -1
  primitive.indices =
      append_index_accessor(model, source.file_triangles, source.file_positions.size());
  primitive.attributes["POSITION"] =
      append_float_accessor(model, to_floats(source.file_positions, path, "source"),
                            TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  primitive.attributes["NORMAL"] =
      append_float_accessor(model, to_floats(base_normals, path, "source normal"),
                            TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  return primitive;
}

//! Target k-1 for every frame k >= 1: POSITION and NORMAL deltas from the base.
void add_morph_targets(tinygltf::Model& model, tinygltf::Primitive& primitive,
                       const std::string& path, const MeshFile& source,
                       const std::vector<std::vector<Vec3>>& frames,
                       const std::vector<Vec3>& base_normals) {
  for (size_t k = 1; k < frames.size(); ++k) {
    const std::string frame = "frame " + std::to_string(k);
    const std::vector<Vec3> positions = in_file_layout(source, frames[k]);
    const std::vector<Vec3> normals =
        vertex_normals(positions, source.file_triangles, base_normals);
    std::map<std::string, int> target;
    target["POSITION"] = append_float_accessor(
        model, to_floats(differences(positions, source.file_positions), path, frame),
        TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    target["NORMAL"] = append_float_accessor(
        model, to_floats(differences(normals, base_normals), path, frame + " normal"),
        TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    primitive.targets.push_back(target);
  }
}

//! mesh.extras.targetNames, which Blender and three.js use as shape-key names.
tinygltf::Value target_names(int target_count) {
  tinygltf::Value::Array names;
  for (int k = 1; k <= target_count; ++k) names.emplace_back(target_name(k));
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(std::move(names));
  return tinygltf::Value(std::move(extras));
}

// ---------------------------------------------------------------------------
// The animation: frame k at time k / fps shows exactly target k-1.

void add_animation(tinygltf::Model& model, const std::string& path, int frame_count,
                   int target_count, double fps) {
  std::vector<float> times(frame_count);
  for (int k = 0; k < frame_count; ++k) {
    times[k] = static_cast<float>(k / fps);
    if (k > 0 && !(times[k] > times[k - 1])) {
      throw OutputError(path + ": frame rate " + std::to_string(fps) +
                        " gives frame times that a float cannot tell apart (expected a "
                        "lower --fps)");
    }
  }
  std::vector<float> weights(static_cast<size_t>(frame_count) * target_count, 0.0f);
  for (int k = 1; k < frame_count; ++k) weights[k * target_count + (k - 1)] = 1.0f;

  tinygltf::AnimationSampler sampler;
  sampler.input = append_float_accessor(model, times, TINYGLTF_TYPE_SCALAR, 0, true);
  sampler.output = append_float_accessor(model, weights, TINYGLTF_TYPE_SCALAR, 0, false);
  sampler.interpolation = "LINEAR";

  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";

  tinygltf::Animation animation;
  animation.name = "interpolation";
  animation.samplers.push_back(sampler);
  animation.channels.push_back(channel);
  model.animations.push_back(animation);
}

tinygltf::Model build_model(const std::string& path, const MeshFile& source,
                            const std::vector<std::vector<Vec3>>& frames,
                            const GltfAnimationOptions& options) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = options.generator;
  model.buffers.emplace_back();

  const std::vector<Vec3> base_normals =
      vertex_normals(source.file_positions, source.file_triangles,
                     std::vector<Vec3>(source.file_positions.size(), Vec3::UnitZ()));
  tinygltf::Primitive primitive = base_primitive(model, path, source, base_normals);
  add_morph_targets(model, primitive, path, source, frames, base_normals);

  const int target_count = static_cast<int>(frames.size()) - 1;
  const std::string name = stem_of(source.path);
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(primitive);
  mesh.weights.assign(target_count, 0.0);
  mesh.extras = target_names(target_count);
  model.meshes.push_back(mesh);

  tinygltf::Node node;
  node.name = name;
  node.mesh = 0;
  model.nodes.push_back(node);

  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  add_animation(model, path, static_cast<int>(frames.size()), target_count, options.fps);
  return model;
}

}  // namespace

void write_gltf_animation(const std::string& path, const MeshFile& source,
                          const std::vector<std::vector<Vec3>>& frames,
                          const GltfAnimationOptions& options) {
  const GltfFormat format = format_of(path);
  check_options(path, options);
  check_source(path, source);
  check_frames(path, source, frames);
  tinygltf::Model model = build_model(path, source, frames, options);

  write_file_atomically(path, [&](std::ostream& stream) {
    tinygltf::TinyGLTF gltf;
    // A stream has nowhere to put a separate .bin: for .gltf, tinygltf embeds
    // the buffer as a base64 data URI; for .glb it becomes the BIN chunk.
    const bool binary = format == GltfFormat::kBinary;
    if (!gltf.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/!binary, binary)) {
      stream.setstate(std::ios::failbit);
    }
  });
}

}  // namespace shellmorph
