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
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "errors.h"
#include "output_layout.h"
#include "source_asset.h"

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

//! The source's extra data, checked against its vertex layouts.
void check_asset(const std::string& prefix, const MeshFile& source) {
  if (!source.asset) return;
  const SourceAsset& asset = *source.asset;
  const size_t file_count = source.file_positions.size();
  if (!asset.file_vertex.empty()) {
    for (size_t v = 0; v < asset.file_vertex.size(); ++v) {
      if (asset.file_vertex[v] < 0 || static_cast<size_t>(asset.file_vertex[v]) >= file_count) {
        throw OutputError(prefix + " output vertex " + std::to_string(v) + " maps to file vertex " +
                          std::to_string(asset.file_vertex[v]) + " (expected 0.." +
                          std::to_string(file_count - 1) + ")");
      }
    }
    if (asset.triangles.size() != source.file_triangles.size()) {
      throw OutputError(prefix + " has " + std::to_string(asset.triangles.size()) +
                        " output triangles (expected " +
                        std::to_string(source.file_triangles.size()) + ", one per file triangle)");
    }
    for (size_t t = 0; t < asset.triangles.size(); ++t) {
      for (const int corner : asset.triangles[t]) {
        if (corner < 0 || static_cast<size_t>(corner) >= asset.file_vertex.size()) {
          throw OutputError(prefix + " output triangle " + std::to_string(t) + " has vertex " +
                            std::to_string(corner) + " (expected 0.." +
                            std::to_string(asset.file_vertex.size() - 1) + ")");
        }
      }
    }
  }
  const size_t output_count = asset.file_vertex.empty() ? file_count : asset.file_vertex.size();
  for (const auto& [name, attribute] : asset.attributes) {
    if (attribute.components < 1 || attribute.components > 4 ||
        attribute.values.size() != output_count * attribute.components) {
      throw OutputError(prefix + " attribute " + name + " has " +
                        std::to_string(attribute.values.size()) + " values (expected " +
                        std::to_string(attribute.components) + " per vertex, for " +
                        std::to_string(output_count) + " vertices)");
    }
    for (const float value : attribute.values) {
      if (!std::isfinite(value)) {
        throw OutputError(prefix + " attribute " + name +
                          " has a non-finite value (expected finite numbers)");
      }
    }
  }
}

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
  check_asset(prefix, source);
}

void check_frames(const std::string& path, const MeshFile& source,
                  const std::vector<std::vector<Vec3>>& frames, int fewest) {
  const int frame_count = static_cast<int>(frames.size());
  if (frame_count < fewest) {
    throw OutputError(path + ": " + std::to_string(frame_count) +
                      " frame(s) to write (expected at least 2: the source and the target)");
  }
  if (frame_count - 1 > kMaxMorphTargets) {
    throw OutputError(path + ": " + std::to_string(frame_count) + " frames need " +
                      std::to_string(frame_count - 1) + " morph targets (expected at most " +
                      std::to_string(kMaxMorphTargets) +
                      ", the limit of common viewers such as Filament, Bevy and WebGL2: "
                      "--frames must be at most " +
                      std::to_string(kMaxMorphTargets + 1) +
                      ", or --split-every N writes several files)");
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
  if (options.first_frame < 0) {
    throw OutputError(path + ": first frame " + std::to_string(options.first_frame) +
                      " (expected 0 or more)");
  }
}

// ---------------------------------------------------------------------------
// Floats: every value is checked to fit, so no infinity reaches the file.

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

//! `to - from` as floats, exactly 0 where the two agree as floats (pinned
//! vertices, unchanged normals), so sparse targets see true zeros.
std::vector<float> float_deltas(const std::vector<Vec3>& to, const std::vector<Vec3>& from,
                                const std::string& path, const std::string& what) {
  const std::vector<float> to_float = to_floats(to, path, what);
  std::vector<float> deltas(to_float.size());
  for (size_t i = 0; i < deltas.size(); ++i) {
    const double base = from[i / 3][i % 3];
    deltas[i] = to_float[i] == static_cast<float>(base)
                    ? 0.0f
                    : static_cast<float>(to[i / 3][i % 3] - base);
  }
  return deltas;
}

// ---------------------------------------------------------------------------
// Buffer, buffer views and accessors. One buffer; one view per array.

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

int tinygltf_type(int components) {
  switch (components) {
    case 1:
      return TINYGLTF_TYPE_SCALAR;
    case 2:
      return TINYGLTF_TYPE_VEC2;
    case 3:
      return TINYGLTF_TYPE_VEC3;
    default:
      return TINYGLTF_TYPE_VEC4;
  }
}

//! Exact per-component bounds of the flat `values`: the floats themselves,
//! widened, so that they print round-trip.
void set_bounds(tinygltf::Accessor& accessor, const std::vector<float>& values, int components) {
  accessor.minValues.assign(components, std::numeric_limits<double>::infinity());
  accessor.maxValues.assign(components, -std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < values.size(); ++i) {
    double& low = accessor.minValues[i % components];
    double& high = accessor.maxValues[i % components];
    low = std::min(low, static_cast<double>(values[i]));
    high = std::max(high, static_cast<double>(values[i]));
  }
}

//! Adds a float accessor of `components` per element over the flat `values`,
//! with exact per-component min/max when asked.
int append_float_accessor(tinygltf::Model& model, const std::vector<float>& values, int components,
                          int target, bool with_bounds) {
  tinygltf::Accessor accessor;
  accessor.bufferView =
      append_buffer_view(model, values.data(), values.size() * sizeof(float), target);
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = tinygltf_type(components);
  accessor.count = values.size() / components;
  if (with_bounds) set_bounds(accessor, values, components);
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

//! The little-endian bytes of `indices` as `component_type` integers.
std::vector<unsigned char> index_bytes(const std::vector<std::uint32_t>& indices,
                                       int component_type) {
  const size_t size = component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                      : component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                                                                                 : 4;
  std::vector<unsigned char> bytes;
  bytes.reserve(size * indices.size());
  for (const std::uint32_t index : indices) {
    for (size_t b = 0; b < size; ++b) bytes.push_back(static_cast<unsigned char>(index >> (8 * b)));
  }
  return bytes;
}

//! A morph-target delta accessor (VEC3 floats, min/max as glTF requires for
//! POSITION): sparse when the non-zero elements and their indices take fewer
//! bytes than the dense array, no data at all when every element is zero.
int append_delta_accessor(tinygltf::Model& model, const std::vector<float>& deltas) {
  const size_t count = deltas.size() / 3;
  std::vector<std::uint32_t> moved;
  std::vector<float> moved_values;
  for (size_t v = 0; v < count; ++v) {
    if (deltas[3 * v] != 0 || deltas[3 * v + 1] != 0 || deltas[3 * v + 2] != 0) {
      moved.push_back(static_cast<std::uint32_t>(v));
      moved_values.insert(moved_values.end(), deltas.begin() + 3 * v, deltas.begin() + 3 * v + 3);
    }
  }
  const int index_type = count <= 256     ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE
                         : count <= 65536 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                          : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  const std::vector<unsigned char> indices = index_bytes(moved, index_type);
  if (indices.size() + moved_values.size() * sizeof(float) >= deltas.size() * sizeof(float)) {
    return append_float_accessor(model, deltas, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  }
  tinygltf::Accessor accessor;
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = TINYGLTF_TYPE_VEC3;
  accessor.count = count;
  set_bounds(accessor, deltas, 3);
  if (!moved.empty()) {
    accessor.sparse.isSparse = true;
    accessor.sparse.count = static_cast<int>(moved.size());
    accessor.sparse.indices.componentType = index_type;
    accessor.sparse.indices.byteOffset = 0;  // tinygltf leaves these uninitialized
    accessor.sparse.values.byteOffset = 0;
    accessor.sparse.indices.bufferView =
        append_buffer_view(model, indices.data(), indices.size(), 0);
    accessor.sparse.values.bufferView =
        append_buffer_view(model, moved_values.data(), moved_values.size() * sizeof(float), 0);
  }
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

//! UNSIGNED_SHORT when every index fits below the primitive-restart value
//! 65535, else UNSIGNED_INT.
int append_index_accessor(tinygltf::Model& model, const std::vector<Triangle>& triangles,
                          size_t vertex_count) {
  std::vector<std::uint32_t> indices;
  indices.reserve(3 * triangles.size());
  for (const Triangle& t : triangles) {
    for (const int corner : t) indices.push_back(static_cast<std::uint32_t>(corner));
  }
  tinygltf::Accessor accessor;
  accessor.type = TINYGLTF_TYPE_SCALAR;
  accessor.count = indices.size();
  accessor.componentType = vertex_count <= 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                                 : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  const std::vector<unsigned char> bytes = index_bytes(indices, accessor.componentType);
  accessor.bufferView =
      append_buffer_view(model, bytes.data(), bytes.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

// ---------------------------------------------------------------------------
// The mesh: base primitive, morph targets, names.

//! What the whole mesh is made of, in the output layout.
struct OutputMesh {
  OutputLayout layout;
  ShadingModel shading;
  std::vector<Vec3> base_positions;
  Shading base_shading;

  OutputMesh(const MeshFile& source, const std::vector<Vec3>& first_frame, bool from_source)
      : layout(output_layout(source)), shading(source, layout) {
    if (from_source) {
      for (const int v : layout.file_vertex) base_positions.push_back(source.file_positions[v]);
      base_shading = shading.base();
    } else {
      base_positions = output_positions(layout, first_frame);
      base_shading = shading.frame(base_positions);
    }
  }
};

//! TANGENT with xyz from `tangents` and the source's handedness w.
std::vector<float> tangent_values(const std::vector<Vec3>& tangents,
                                  const VertexAttribute& source_tangent, const std::string& path) {
  std::vector<float> values;
  const std::vector<float> xyz = to_floats(tangents, path, "tangent");
  for (size_t v = 0; v < tangents.size(); ++v) {
    values.insert(values.end(), xyz.begin() + 3 * v, xyz.begin() + 3 * v + 3);
    values.push_back(source_tangent.values[4 * v + 3]);
  }
  return values;
}

//! The base primitive: the source (or the part's first frame) in the output
//! layout, with its shading and the source's other attributes.
tinygltf::Primitive base_primitive(tinygltf::Model& model, const std::string& path,
                                   const MeshFile& source, const OutputMesh& mesh) {
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;  // tinygltf would write -1
  primitive.indices =
      append_index_accessor(model, mesh.layout.triangles, mesh.base_positions.size());
  primitive.attributes["POSITION"] = append_float_accessor(
      model, to_floats(mesh.base_positions, path, "source"), 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  primitive.attributes["NORMAL"] =
      append_float_accessor(model, to_floats(mesh.base_shading.normals, path, "source normal"), 3,
                            TINYGLTF_TARGET_ARRAY_BUFFER, true);
  if (!source.asset) return primitive;
  for (const auto& [name, attribute] : source.asset->attributes) {
    if (name == "NORMAL") continue;
    const std::vector<float> values =
        name == "TANGENT" && !mesh.base_shading.tangents.empty()
            ? tangent_values(mesh.base_shading.tangents, attribute, path)
            : attribute.values;
    primitive.attributes[name] = append_float_accessor(model, values, attribute.components,
                                                       TINYGLTF_TARGET_ARRAY_BUFFER, true);
  }
  primitive.material = source.asset->material;
  return primitive;
}

//! Target k-1 for every frame k >= 1: POSITION, NORMAL (and TANGENT) deltas
//! from the base.
void add_morph_targets(tinygltf::Model& model, tinygltf::Primitive& primitive,
                       const std::string& path, const OutputMesh& mesh,
                       const std::vector<std::vector<Vec3>>& frames) {
  for (size_t k = 1; k < frames.size(); ++k) {
    const std::string frame = "frame " + std::to_string(k);
    const std::vector<Vec3> positions = output_positions(mesh.layout, frames[k]);
    const Shading shading = mesh.shading.frame(positions);
    std::map<std::string, int> target;
    target["POSITION"] =
        append_delta_accessor(model, float_deltas(positions, mesh.base_positions, path, frame));
    target["NORMAL"] = append_delta_accessor(
        model, float_deltas(shading.normals, mesh.base_shading.normals, path, frame + " normal"));
    if (!shading.tangents.empty()) {
      target["TANGENT"] = append_delta_accessor(
          model,
          float_deltas(shading.tangents, mesh.base_shading.tangents, path, frame + " tangent"));
    }
    primitive.targets.push_back(target);
  }
}

//! mesh.extras.targetNames, which Blender and three.js use as shape-key names.
tinygltf::Value target_names(int first_frame, int target_count) {
  tinygltf::Value::Array names;
  for (int k = 1; k <= target_count; ++k) names.emplace_back(target_name(first_frame + k));
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(std::move(names));
  return tinygltf::Value(std::move(extras));
}

// ---------------------------------------------------------------------------
// Material, textures, images and nodes of the source.

//! The source's materials, textures and samplers as they were, and its
//! asset.copyright; images with bytes go into buffer views, so the output is
//! one file.
void add_materials(tinygltf::Model& model, const SourceAsset& asset) {
  model.materials = asset.materials.materials;
  model.textures = asset.materials.textures;
  model.samplers = asset.materials.samplers;
  model.asset.copyright = asset.materials.asset.copyright;
  model.extensionsUsed = asset.materials.extensionsUsed;
  model.extensionsRequired = asset.materials.extensionsRequired;
  for (tinygltf::Image image : asset.materials.images) {
    if (!image.image.empty()) {
      image.bufferView = append_buffer_view(model, image.image.data(), image.image.size(), 0);
      image.uri.clear();
      image.image.clear();
    }
    model.images.push_back(std::move(image));
  }
}

//! The nodes that place the mesh (the source's node path, or one node named
//! `name`); returns the index of the node that draws it.
int add_nodes(tinygltf::Model& model, const MeshFile& source, const std::string& name) {
  std::vector<tinygltf::Node> path;
  if (source.asset) path = source.asset->node_path;
  if (path.empty()) path.emplace_back();
  if (path.back().name.empty()) path.back().name = name;
  for (size_t n = 0; n + 1 < path.size(); ++n) path[n].children = {static_cast<int>(n + 1)};
  path.back().mesh = 0;
  model.nodes = path;
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  return static_cast<int>(path.size()) - 1;
}

// ---------------------------------------------------------------------------
// The animation: frame k at time k / fps shows exactly target k-1.

void add_animation(tinygltf::Model& model, const std::string& path, int frame_count,
                   int target_count, double fps, int node) {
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
  sampler.input = append_float_accessor(model, times, 1, 0, true);
  sampler.output = append_float_accessor(model, weights, 1, 0, false);
  sampler.interpolation = "LINEAR";

  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = node;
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

  const OutputMesh mesh(source, frames.front(), options.first_frame == 0);
  tinygltf::Primitive primitive = base_primitive(model, path, source, mesh);
  const int target_count = static_cast<int>(frames.size()) - 1;
  if (target_count > 0) add_morph_targets(model, primitive, path, mesh, frames);

  const std::string name = stem_of(source.path);
  tinygltf::Mesh gltf_mesh;
  gltf_mesh.name =
      source.asset && !source.asset->mesh_name.empty() ? source.asset->mesh_name : name;
  gltf_mesh.primitives.push_back(primitive);
  if (target_count > 0) {
    gltf_mesh.weights.assign(target_count, 0.0);
    gltf_mesh.extras = target_names(options.first_frame, target_count);
  }
  model.meshes.push_back(gltf_mesh);

  const int node = add_nodes(model, source, name);
  if (target_count > 0)
    add_animation(model, path, static_cast<int>(frames.size()), target_count, options.fps, node);
  if (source.asset) add_materials(model, *source.asset);
  return model;
}

// ---------------------------------------------------------------------------
// Serialization: one JSON text for both formats.

//! The model as .gltf JSON, indented by 2, the buffer as a base64 data URI.
std::string gltf_json(tinygltf::Model& model) {
  std::ostringstream text;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, text, /*prettyPrint=*/true, /*writeBinary=*/false)) {
    throw std::logic_error("tinygltf could not serialize the model");
  }
  return text.str();
}

//! The buffer's "uri" member as tinygltf writes it (keys sorted: after
//! "byteLength", the buffer's only other member).
const char* const kBufferUri = ",\n      \"uri\": \"data:application/octet-stream;base64,";

//! The .gltf text without the buffer's data URI: the JSON of a .glb.
std::string without_buffer_uri(const std::string& json) {
  const size_t begin = json.find(kBufferUri);
  const size_t end =
      begin == std::string::npos ? begin : json.find('"', begin + std::strlen(kBufferUri));
  if (end == std::string::npos || json.find(kBufferUri, end) != std::string::npos) {
    throw std::logic_error("unexpected buffer uri in tinygltf's JSON");
  }
  return json.substr(0, begin) + json.substr(end + 1);
}

void append_u32(std::string& bytes, std::uint32_t value) {
  for (int b = 0; b < 4; ++b) bytes.push_back(static_cast<char>((value >> (8 * b)) & 0xFF));
}

//! A GLB container (glTF 2.0 §4.4): header, JSON chunk padded with spaces,
//! BIN chunk padded with zeros.
std::string glb_bytes(std::string json, const std::vector<unsigned char>& bin) {
  json.resize((json.size() + 3) / 4 * 4, ' ');
  const size_t bin_length = (bin.size() + 3) / 4 * 4;
  const size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin_length);
  if (total > std::numeric_limits<std::uint32_t>::max()) {
    throw OutputError(
        "the animation needs " + std::to_string(total) +
        " bytes (expected at most 4 GiB, the GLB limit; write .gltf or fewer frames)");
  }
  std::string bytes = "glTF";
  append_u32(bytes, 2);
  append_u32(bytes, static_cast<std::uint32_t>(total));
  append_u32(bytes, static_cast<std::uint32_t>(json.size()));
  bytes += "JSON";
  bytes += json;
  if (!bin.empty()) {
    append_u32(bytes, static_cast<std::uint32_t>(bin_length));
    bytes += std::string("BIN\0", 4);
    bytes.append(bin.begin(), bin.end());
    bytes.resize(bytes.size() + bin_length - bin.size(), '\0');
  }
  return bytes;
}

//! The model as the bytes of a .gltf or .glb file, written atomically.
void write_model(const std::string& path, GltfFormat format, tinygltf::Model& model) {
  const std::string json = gltf_json(model);
  const std::string contents = format == GltfFormat::kBinary
                                   ? glb_bytes(without_buffer_uri(json), model.buffers.front().data)
                                   : json;
  write_file_atomically(path, [&](std::ostream& stream) { stream << contents; });
}

}  // namespace

void write_gltf_animation(const std::string& path, const MeshFile& source,
                          const std::vector<std::vector<Vec3>>& frames,
                          const GltfAnimationOptions& options) {
  const GltfFormat format = format_of(path);
  check_options(path, options);
  check_source(path, source);
  check_frames(path, source, frames, 2);
  tinygltf::Model model = build_model(path, source, frames, options);
  write_model(path, format, model);
}

void write_gltf_mesh(const std::string& path, const MeshFile& source,
                     const std::vector<Vec3>& positions, const std::string& generator) {
  const GltfFormat format = format_of(path);
  check_source(path, source);
  check_frames(path, source, {positions}, 1);
  GltfAnimationOptions options;
  options.generator = generator;
  options.first_frame = 1;  // the base is `positions`, not the source
  tinygltf::Model model = build_model(path, source, {positions}, options);
  write_model(path, format, model);
}

std::vector<std::string> part_paths(const std::string& path, int parts) {
  const std::string::size_type slash = path.rfind('/');
  const std::string::size_type dot = path.rfind('.');
  const bool has_extension =
      dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  const std::string stem = has_extension ? path.substr(0, dot) : path;
  const std::string extension = has_extension ? path.substr(dot) : "";
  std::vector<std::string> paths;
  for (int p = 1; p <= parts; ++p) {
    char number[16];
    std::snprintf(number, sizeof(number), "_part%03d", p);
    paths.push_back(stem + number + extension);
  }
  return paths;
}

std::vector<std::string> write_gltf_animation_parts(const std::string& path, const MeshFile& source,
                                                    const std::vector<std::vector<Vec3>>& frames,
                                                    const GltfAnimationOptions& options,
                                                    int targets_per_part) {
  if (targets_per_part < 1 || targets_per_part > kMaxMorphTargets) {
    throw OutputError(path + ": " + std::to_string(targets_per_part) +
                      " morph targets per file (expected 1 to " + std::to_string(kMaxMorphTargets) +
                      ")");
  }
  format_of(path);
  const int frame_count = static_cast<int>(frames.size());
  const int parts = std::max(1, (frame_count - 2) / targets_per_part + 1);
  const std::vector<std::string> paths = part_paths(path, parts);
  for (int p = 0; p < parts; ++p) {
    const int first = p * targets_per_part;
    const int last = std::min(first + targets_per_part, frame_count - 1);
    GltfAnimationOptions part = options;
    part.first_frame = options.first_frame + first;
    write_gltf_animation(
        paths[p], source,
        std::vector<std::vector<Vec3>>(frames.begin() + first, frames.begin() + last + 1), part);
  }
  return paths;
}

}  // namespace shellmorph
