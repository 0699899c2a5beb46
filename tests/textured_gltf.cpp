#include "textured_gltf.h"

#include <tiny_gltf.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "test_meshes.h"

namespace shellmorph {
namespace {

// A 1x2 RGB PNG (orange over blue), made once with Python's zlib.
const unsigned char kPng[] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
    0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0x16,
    0xe3, 0x21, 0x70, 0x00, 0x00, 0x00, 0x10, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xf8,
    0xdf, 0xc0, 0xc0, 0xc0, 0xd0, 0xf0, 0x1f, 0x00, 0x0c, 0x00, 0x02, 0xff, 0xd3, 0x8d, 0xa5,
    0x10, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};

// The box's sides, corners counter-clockwise from outside; corner v is at
// (bit 0, bit 1, bit 2) of v.
const int kSides[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                          {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};

class ModelBuilder {
 public:
  ModelBuilder() { model.buffers.emplace_back(); }

  int view(const void* bytes, size_t size, int target) {
    std::vector<unsigned char>& data = model.buffers[0].data;
    data.resize((data.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = size;
    view.target = target;
    const auto* begin = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), begin, begin + size);
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size()) - 1;
  }

  template <typename T>
  int accessor(const std::vector<T>& values, int component_type, int type, int components,
               int target, bool normalized = false, bool bounds = false) {
    tinygltf::Accessor accessor;
    accessor.bufferView = view(values.data(), values.size() * sizeof(T), target);
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.normalized = normalized;
    accessor.count = values.size() / components;
    if (bounds) {
      accessor.minValues.assign(components, INFINITY);
      accessor.maxValues.assign(components, -INFINITY);
      for (size_t i = 0; i < values.size(); ++i) {
        accessor.minValues[i % components] =
            std::min<double>(accessor.minValues[i % components], values[i]);
        accessor.maxValues[i % components] =
            std::max<double>(accessor.maxValues[i % components], values[i]);
      }
    }
    model.accessors.push_back(accessor);
    return static_cast<int>(model.accessors.size()) - 1;
  }

  tinygltf::Model model;
};

tinygltf::Primitive box_primitive(ModelBuilder& builder, const TexturedBoxOptions& options) {
  std::vector<float> positions, normals, tangents, uv0, uv1, weights;
  std::vector<std::uint8_t> colors, joints;
  std::vector<std::uint16_t> indices;
  const float corner_uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int side = 0; side < 6; ++side) {
    const int axis = side < 2 ? 2 : side < 4 ? 1 : 0;
    const float outward = side % 2 == 0 ? -1.0f : 1.0f;
    for (int c = 0; c < 4; ++c) {
      const int v = kSides[side][c];
      positions.insert(positions.end(),
                       {static_cast<float>((v & 1) * options.stretch),
                        static_cast<float>((v >> 1) & 1), static_cast<float>((v >> 2) & 1)});
      float normal[3] = {0, 0, 0};
      normal[axis] = outward;
      normals.insert(normals.end(), normal, normal + 3);
      float tangent[3] = {0, 0, 0};
      tangent[(axis + 1) % 3] = 1;
      tangents.insert(tangents.end(),
                      {tangent[0], tangent[1], tangent[2], side % 2 ? 1.0f : -1.0f});
      uv0.insert(uv0.end(), {0.125f * side + 0.125f * corner_uv[c][0], corner_uv[c][1]});
      uv1.insert(uv1.end(), {0.5f * corner_uv[c][0], 0.5f * corner_uv[c][1]});
      colors.insert(colors.end(), {static_cast<std::uint8_t>(40 * side),
                                   static_cast<std::uint8_t>(60 * c), 200, 255});
      joints.insert(joints.end(), {0, 0, 0, 0});
      weights.insert(weights.end(), {1, 0, 0, 0});
    }
    const std::uint16_t base = static_cast<std::uint16_t>(4 * side);
    for (const int k : {0, 1, 2, 0, 2, 3}) indices.push_back(static_cast<std::uint16_t>(base + k));
  }
  const int vertex_data = TINYGLTF_TARGET_ARRAY_BUFFER;
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.material = 0;
  primitive.indices =
      builder.accessor(indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, 1,
                       TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  primitive.attributes["POSITION"] = builder.accessor(
      positions, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3, vertex_data, false, true);
  primitive.attributes["NORMAL"] =
      builder.accessor(normals, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3, vertex_data);
  primitive.attributes["TANGENT"] =
      builder.accessor(tangents, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 4, vertex_data);
  primitive.attributes["TEXCOORD_0"] =
      builder.accessor(uv0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 2, vertex_data);
  primitive.attributes["TEXCOORD_1"] =
      builder.accessor(uv1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 2, vertex_data);
  primitive.attributes["COLOR_0"] = builder.accessor(colors, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                                     TINYGLTF_TYPE_VEC4, 4, vertex_data, true);
  if (options.joints) {
    primitive.attributes["JOINTS_0"] = builder.accessor(
        joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, 4, vertex_data);
    primitive.attributes["WEIGHTS_0"] = builder.accessor(weights, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                         TINYGLTF_TYPE_VEC4, 4, vertex_data);
  }
  return primitive;
}

tinygltf::Material painted() {
  tinygltf::Material material;
  material.name = "painted";
  material.pbrMetallicRoughness.baseColorFactor = {0.8, 0.7, 0.6, 1.0};
  material.pbrMetallicRoughness.baseColorTexture.index = 0;
  tinygltf::Value::Object transform;
  transform["offset"] =
      tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(0.5), tinygltf::Value(0.0)});
  material.pbrMetallicRoughness.baseColorTexture.extensions["KHR_texture_transform"] =
      tinygltf::Value(transform);
  material.pbrMetallicRoughness.metallicFactor = 0.25;
  material.pbrMetallicRoughness.roughnessFactor = 0.75;
  material.normalTexture.index = 0;
  material.normalTexture.texCoord = 1;
  material.normalTexture.scale = 0.5;
  material.emissiveFactor = {0.1, 0.2, 0.3};
  material.alphaMode = "MASK";
  material.alphaCutoff = 0.3;
  material.doubleSided = true;
  return material;
}

//! Keeps an image's uri as it is instead of encoding its pixels.
bool keep_uri(const std::string*, const std::string*, const tinygltf::Image* image, bool,
              std::string* out_uri, void*) {
  *out_uri = image->uri;
  return true;
}

}  // namespace

std::string textured_box_png() {
  return std::string(reinterpret_cast<const char*>(kPng), sizeof(kPng));
}

std::string write_textured_box(const std::string& name, const TexturedBoxOptions& options) {
  ModelBuilder builder;
  tinygltf::Model& model = builder.model;
  model.asset.version = "2.0";
  model.asset.copyright = "2026 Test Artist";

  tinygltf::Mesh mesh;
  mesh.name = "box";
  mesh.primitives.push_back(box_primitive(builder, options));
  for (int p = 0; p < options.extra_primitives; ++p) mesh.primitives.push_back(mesh.primitives[0]);
  model.meshes.push_back(mesh);
  for (int m = 1; m <= options.extra_meshes; ++m) {
    model.meshes.push_back(mesh);
    model.meshes.back().name = "box" + std::to_string(m);
  }

  model.materials.push_back(painted());
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  sampler.wrapT = TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT;
  model.samplers.push_back(sampler);
  tinygltf::Texture texture;
  texture.sampler = 0;
  texture.source = 0;
  model.textures.push_back(texture);
  tinygltf::Image image;
  image.name = "swatch";
  if (options.external_image) {
    image.uri = name + ".png";
    write_temp_file(image.uri, textured_box_png());
  } else {
    image.mimeType = "image/png";
    image.bufferView = builder.view(kPng, sizeof(kPng), 0);
  }
  model.images.push_back(image);
  model.extensionsUsed = {"KHR_lights_punctual", "KHR_texture_transform"};  // the first unused

  tinygltf::Node root;
  root.name = "root";
  root.translation = {1, 2, 3};
  root.children = {1};
  tinygltf::Node box;
  box.name = "box";
  box.mesh = 0;
  if (options.matrix) {
    box.matrix = {0, 0, -2, 0, 0, 2, 0, 0, 2, 0, 0, 0, 0, 0, 0, 1};
  } else {
    box.rotation = {0, std::sqrt(0.5), 0, std::sqrt(0.5)};
    box.scale = {2, 2, 2};
  }
  model.nodes = {root, box};
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  const std::string path = temp_dir() + "/" + name;
  const bool binary = options.binary || (name.size() > 4 && name.substr(name.size() - 4) == ".glb");
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(keep_uri, nullptr);
  if (!writer.WriteGltfSceneToFile(&model, path, /*embedImages=*/false, /*embedBuffers=*/true,
                                   /*prettyPrint=*/true, binary)) {
    throw std::runtime_error("cannot write " + path);
  }
  return path;
}

}  // namespace shellmorph
