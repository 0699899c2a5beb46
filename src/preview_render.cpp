#include "preview_render.h"

#include "atomic_file.h"
#include "errors.h"
#include "gltf_accessor.h"

#include <png.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <filesystem>
#include <limits>
#include <ostream>

namespace shellmorph {
namespace {

// ---------------------------------------------------------------------------
// Reading the animation.

bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                  const unsigned char*, int, void*) {
  return true;  // the preview shades geometry only
}

tinygltf::Model load_model(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": cannot open (Is a directory)");
  if (!std::filesystem::exists(path, ec))
    throw InputError(path + ": cannot open (No such file or directory)");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(ignore_image, nullptr);
  tinygltf::Model model;
  std::string error, warning;
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  bool loaded = false;
  if (ext == ".glb")
    loaded = loader.LoadBinaryFromFile(&model, &error, &warning, path);
  else if (ext == ".gltf")
    loaded = loader.LoadASCIIFromFile(&model, &error, &warning, path);
  else
    throw InputError(path + ": unsupported format '" + ext + "' (expected .glb or .gltf)");
  if (!loaded) {
    std::replace(error.begin(), error.end(), '\n', ' ');
    while (!error.empty() && error.back() == ' ') error.pop_back();
    throw InputError(path + ": cannot read glTF: " + (error.empty() ? "malformed file" : error));
  }
  return model;
}

std::vector<Vec3> to_points(const std::vector<double>& values) {
  std::vector<Vec3> points(values.size() / 3);
  for (size_t i = 0; i < points.size(); ++i)
    points[i] = Vec3(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
  return points;
}

//! The key times and weights (one vector of target weights per key) of the
//! first animation channel that animates the weights of a node with `mesh`.
bool read_weight_keys(const tinygltf::Model& model, int mesh, size_t targets,
                      const std::string& path, std::vector<double>& times,
                      std::vector<std::vector<double>>& weights) {
  for (const tinygltf::Animation& animation : model.animations) {
    for (const tinygltf::AnimationChannel& channel : animation.channels) {
      if (channel.target_path != "weights" || channel.target_node < 0 ||
          channel.target_node >= static_cast<int>(model.nodes.size()) ||
          model.nodes[channel.target_node].mesh != mesh || channel.sampler < 0 ||
          channel.sampler >= static_cast<int>(animation.samplers.size()))
        continue;
      const tinygltf::AnimationSampler& sampler = animation.samplers[channel.sampler];
      times = decode_accessor(model, sampler.input, path, "animation input");
      const std::vector<double> values = decode_accessor(model, sampler.output, path, "weights");
      const bool cubic = sampler.interpolation == "CUBICSPLINE";
      const size_t per_key = targets * (cubic ? 3 : 1);
      if (times.empty() || values.size() != times.size() * per_key)
        throw InputError(path + ": animation weights: " + std::to_string(values.size()) +
                         " values for " + std::to_string(times.size()) + " keys (expected " +
                         std::to_string(per_key) + " per key)");
      for (size_t k = 0; k < times.size(); ++k) {
        const auto first = values.begin() + k * per_key + (cubic ? targets : 0);
        weights.emplace_back(first, first + targets);
      }
      return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------
// Drawing.

//! The fixed view: looking at the scene from the front, a little from the
//! right and above (+Y up, as in glTF).
struct Camera {
  Vec3 right, up, back;
  Camera() {
    back = Vec3(0.55, 0.45, 1.0).normalized();
    right = Vec3(0, 1, 0).cross(back).normalized();
    up = back.cross(right);
  }
  Vec3 view(const Vec3& p) const { return Vec3(p.dot(right), p.dot(up), p.dot(back)); }
};

struct Tile {
  int x0 = 0, width = 0, height = 0;
  double scale = 1, cx = 0, cy = 0;  //!< view units to pixels, view centre
};

//! Draws `positions` into the tile: flat Lambert shading (two-sided, so an
//! inward-facing surface is not black), nearer triangles over farther ones.
//! `alpha` < 1 blends the colour over what is there (the faint linear blend).
void draw_mesh(Image& image, const Tile& tile, const Camera& camera,
               const std::vector<Triangle>& triangles, const std::vector<Vec3>& positions,
               const double colour[3], double alpha) {
  std::vector<double> depth(static_cast<size_t>(tile.width) * tile.height,
                            -std::numeric_limits<double>::infinity());
  std::vector<Vec3> screen(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    const Vec3 p = camera.view(positions[v]);
    screen[v] = Vec3(tile.width / 2.0 + (p.x() - tile.cx) * tile.scale,
                     tile.height / 2.0 - (p.y() - tile.cy) * tile.scale, p.z());
  }
  const Vec3 light = Vec3(-0.3, 0.6, 1.0).normalized();  // in view space
  for (const Triangle& t : triangles) {
    const Vec3 &a = screen[t[0]], &b = screen[t[1]], &c = screen[t[2]];
    const Vec3 normal =
        camera.view((positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]));
    if (normal.norm() == 0) continue;
    const double shade = 0.2 + 0.8 * std::abs(normal.normalized().dot(light));
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (area == 0) continue;
    const int xmin = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int xmax =
        std::min(tile.width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int ymin = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int ymax =
        std::min(tile.height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = ymin; y <= ymax; ++y) {
      for (int x = xmin; x <= xmax; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        // Barycentric weights from signed areas; inside when all agree with `area`.
        const double wa = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
        const double wb = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
        const double wc = 1 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const double z = wa * a.z() + wb * b.z() + wc * c.z();
        double& nearest = depth[static_cast<size_t>(y) * tile.width + x];
        if (z <= nearest) continue;
        nearest = z;
        std::uint8_t* pixel = &image.rgb[3 * (static_cast<size_t>(y) * image.width + tile.x0 + x)];
        for (int i = 0; i < 3; ++i) {
          const double lit = std::min(255.0, colour[i] * shade);
          const double base = alpha < 1 ? kPreviewBackground[i] : pixel[i];
          pixel[i] = static_cast<std::uint8_t>(std::lround(base + alpha * (lit - base)));
        }
      }
    }
  }
}

}  // namespace

AnimationFrames read_animation_frames(const std::string& path) {
  const tinygltf::Model model = load_model(path);
  if (model.meshes.size() != 1 || model.meshes[0].primitives.size() != 1)
    throw InputError(path + ": " + std::to_string(model.meshes.size()) +
                     " meshes (expected one mesh with one triangle primitive)");
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  if (primitive.mode != TINYGLTF_MODE_TRIANGLES && primitive.mode != -1)
    throw InputError(path + ": the primitive is not made of triangles (expected mode 4)");
  const auto position = primitive.attributes.find("POSITION");
  if (position == primitive.attributes.end())
    throw InputError(path + ": the primitive has no POSITION");
  const std::vector<Vec3> base =
      to_points(decode_accessor(model, position->second, path, "POSITION"));
  if (base.empty()) throw InputError(path + ": the mesh has no vertices");

  AnimationFrames result;
  std::vector<double> indices;
  if (primitive.indices >= 0) {
    indices = decode_accessor(model, primitive.indices, path, "indices");
  } else {
    for (size_t i = 0; i < base.size(); ++i) indices.push_back(static_cast<double>(i));
  }
  for (size_t i = 0; i + 2 < indices.size(); i += 3) {
    Triangle t;
    for (int j = 0; j < 3; ++j) {
      const double index = indices[i + j];
      if (index < 0 || index >= static_cast<double>(base.size()))
        throw InputError(path + ": index " + std::to_string(static_cast<long long>(index)) +
                         " out of range (the mesh has " + std::to_string(base.size()) +
                         " vertices)");
      t[j] = static_cast<int>(index);
    }
    result.triangles.push_back(t);
  }

  std::vector<std::vector<Vec3>> deltas;
  for (const auto& target : primitive.targets) {
    const auto delta = target.find("POSITION");
    deltas.push_back(delta == target.end() ? std::vector<Vec3>(base.size(), Vec3::Zero())
                                           : to_points(decode_accessor(model, delta->second, path,
                                                                       "target POSITION")));
    if (deltas.back().size() != base.size())
      throw InputError(path + ": a morph target has " + std::to_string(deltas.back().size()) +
                       " positions (expected " + std::to_string(base.size()) + ")");
  }

  std::vector<std::vector<double>> weights;
  if (!read_weight_keys(model, 0, deltas.size(), path, result.times, weights)) {
    // No animation: the base, then each target at full weight.
    for (size_t k = 0; k <= deltas.size(); ++k) {
      std::vector<double> w(deltas.size(), 0.0);
      if (k > 0) w[k - 1] = 1;
      weights.push_back(w);
      result.times.push_back(static_cast<double>(k));
    }
  }
  std::vector<size_t> order(result.times.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return result.times[a] < result.times[b]; });
  std::vector<double> sorted_times;
  for (size_t k : order) {
    std::vector<Vec3> frame = base;
    for (size_t target = 0; target < deltas.size(); ++target)
      if (weights[k][target] != 0)
        for (size_t v = 0; v < frame.size(); ++v)
          frame[v] += weights[k][target] * deltas[target][v];
    result.frames.push_back(std::move(frame));
    sorted_times.push_back(result.times[k]);
  }
  result.times = sorted_times;
  return result;
}

std::vector<int> preview_frame_indices(int frame_count, int count) {
  count = std::max(1, std::min(count, frame_count));
  std::vector<int> indices;
  for (int i = 0; i < count; ++i)
    indices.push_back(count == 1 ? 0
                                 : static_cast<int>(std::lround(static_cast<double>(i) *
                                                                (frame_count - 1) / (count - 1))));
  return indices;
}

namespace {

//! The sheet drawn `factor` times larger in each direction (for smoothing):
//! tiles of factor * (width / tiles) pixels.
Image render_sheet(const AnimationFrames& animation, const PreviewOptions& options, int factor) {
  const int frame_count = static_cast<int>(animation.frames.size());
  const std::vector<int> chosen = preview_frame_indices(frame_count, options.frames);
  Image image;
  image.width = options.width * factor;
  image.height = options.height * factor;
  image.rgb.resize(static_cast<size_t>(image.width) * image.height * 3);
  for (size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = kPreviewBackground[i % 3];

  // One framing for every tile: the view-space box of all frames.
  const Camera camera;
  Vec3 low = Vec3::Constant(std::numeric_limits<double>::infinity()), high = -low;
  for (const std::vector<Vec3>& frame : animation.frames)
    for (const Vec3& p : frame) {
      low = low.cwiseMin(camera.view(p));
      high = high.cwiseMax(camera.view(p));
    }
  const int tiles = static_cast<int>(chosen.size());
  const int tile_width = options.width / tiles * factor;
  const int gap = tile_width > 20 * factor ? 2 * factor : 0;  // a background line between tiles
  const Vec3 extent = (high - low).cwiseMax(Vec3::Constant(1e-12));
  const double scale = 0.9 * std::min((tile_width - gap) / extent.x(), image.height / extent.y());

  const std::vector<Vec3>& first = animation.frames.front();
  const std::vector<Vec3>& last = animation.frames.back();
  const double start = animation.times.front(), span = animation.times.back() - start;
  const double mesh_colour[3] = {225, 170, 110};
  const double linear_colour[3] = {90, 140, 235};
  for (int i = 0; i < tiles; ++i) {
    Tile tile;
    tile.x0 = i * tile_width + gap / 2;
    tile.width = tile_width - gap;
    tile.height = image.height;
    tile.scale = scale;
    tile.cx = (low.x() + high.x()) / 2;
    tile.cy = (low.y() + high.y()) / 2;
    const int k = chosen[i];
    if (options.compare_linear) {
      const double t = span > 0 ? (animation.times[k] - start) / span
                                : static_cast<double>(k) / std::max(1, frame_count - 1);
      std::vector<Vec3> linear(first.size());
      for (size_t v = 0; v < first.size(); ++v) linear[v] = first[v] + t * (last[v] - first[v]);
      draw_mesh(image, tile, camera, animation.triangles, linear, linear_colour, 0.35);
    }
    draw_mesh(image, tile, camera, animation.triangles, animation.frames[k], mesh_colour, 1.0);
  }
  return image;
}

}  // namespace

Image render_contact_sheet(const AnimationFrames& animation, const PreviewOptions& options) {
  // Drawn 3 times larger and averaged down: smooth edges; a pixel is
  // exactly background only where no sample hit the mesh.
  constexpr int kFactor = 3;
  const Image large = render_sheet(animation, options, kFactor);
  Image image;
  image.width = options.width;
  image.height = options.height;
  image.rgb.resize(static_cast<size_t>(image.width) * image.height * 3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int dy = 0; dy < kFactor; ++dy)
          for (int dx = 0; dx < kFactor; ++dx)
            sum += large.rgb[3 * ((static_cast<size_t>(y) * kFactor + dy) * large.width +
                                  x * kFactor + dx) +
                             c];
        image.rgb[3 * (static_cast<size_t>(y) * image.width + x) + c] =
            static_cast<std::uint8_t>((sum + kFactor * kFactor / 2) / (kFactor * kFactor));
      }
  return image;
}

namespace {

void write_to_stream(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::ostream*>(png_get_io_ptr(png));
  out->write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(length));
}

void flush_stream(png_structp png) { static_cast<std::ostream*>(png_get_io_ptr(png))->flush(); }

//! libpng reports errors by longjmp; nothing here owns resources across it.
bool encode_png(std::ostream& out, const Image& image, std::vector<png_bytep>& rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_set_write_fn(png, &out, write_to_stream, flush_stream);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void write_png(const std::string& path, const Image& image) {
  std::vector<png_bytep> rows(static_cast<size_t>(image.height));
  for (int y = 0; y < image.height; ++y)
    rows[y] = const_cast<png_bytep>(&image.rgb[3 * static_cast<size_t>(y) * image.width]);
  write_file_atomically(path, [&](std::ostream& out) {
    if (!encode_png(out, image, rows))
      throw OutputError(path + ": cannot write (PNG encoding failed)");
  });
}

}  // namespace shellmorph
