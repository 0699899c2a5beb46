// The contact sheet: size, one tile per chosen frame, the fixed camera, and
// the round trip from a written animation back to its frames.

#include "preview_render.h"

#include "errors.h"
#include "gltf_validator.h"
#include "gltf_writer.h"
#include "mesh_io.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

namespace shellmorph {
namespace {

bool is_background(const Image& image, int x, int y) {
  const std::uint8_t* p = &image.rgb[3 * (static_cast<size_t>(y) * image.width + x)];
  return p[0] == kPreviewBackground[0] && p[1] == kPreviewBackground[1] &&
         p[2] == kPreviewBackground[2];
}

//! Pixels that are not background in columns [x0, x1).
int drawn_pixels(const Image& image, int x0, int x1) {
  int count = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = x0; x < x1; ++x) count += is_background(image, x, y) ? 0 : 1;
  return count;
}

//! The unit box sliding along +x by 3 over `frames` frames.
AnimationFrames sliding_box(int frames) {
  const TriangleMesh box = unit_box();
  AnimationFrames animation;
  animation.triangles = box.triangles;
  for (int k = 0; k < frames; ++k) {
    std::vector<Vec3> frame = box.positions;
    for (Vec3& p : frame) p.x() += 3.0 * k / (frames - 1);
    animation.frames.push_back(frame);
    animation.times.push_back(k / 24.0);
  }
  return animation;
}

TEST(PreviewRender, FrameIndicesAreEvenlySpacedFromFirstToLast) {
  EXPECT_EQ(preview_frame_indices(24, 4), (std::vector<int>{0, 8, 15, 23}));
  EXPECT_EQ(preview_frame_indices(5, 8), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(preview_frame_indices(10, 1), (std::vector<int>{0}));
}

TEST(PreviewRender, SheetHasTheSizeAndOneDrawnTilePerFrame) {
  PreviewOptions options;
  options.frames = 4;
  options.width = 400;
  options.height = 100;
  const Image image = render_contact_sheet(sliding_box(10), options);
  ASSERT_EQ(image.width, 400);
  ASSERT_EQ(image.height, 100);
  ASSERT_EQ(image.rgb.size(), 400u * 100u * 3u);
  int drawn_tiles = 0;
  for (int tile = 0; tile < 4; ++tile)
    drawn_tiles += drawn_pixels(image, tile * 100, tile * 100 + 100) > 0;
  EXPECT_EQ(drawn_tiles, 4);
}

TEST(PreviewRender, OneCameraForAllTilesShowsTheMotion) {
  // The box moves right: its drawn pixels move right from tile to tile.
  PreviewOptions options;
  options.frames = 3;
  options.width = 300;
  options.height = 100;
  const Image image = render_contact_sheet(sliding_box(3), options);
  std::vector<double> centres;
  for (int tile = 0; tile < 3; ++tile) {
    double sum = 0;
    int count = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < 100; ++x)
        if (!is_background(image, tile * 100 + x, y)) sum += x, ++count;
    ASSERT_GT(count, 0);
    centres.push_back(sum / count);
  }
  EXPECT_LT(centres[0] + 10, centres[1]);
  EXPECT_LT(centres[1] + 10, centres[2]);
}

TEST(PreviewRender, CompareLinearDrawsMoreThanTheFrameAlone) {
  // A box whose middle frame stays put while the ends move: the linear blend
  // of the middle frame is elsewhere and shows beside it.
  AnimationFrames animation = sliding_box(3);
  animation.frames[1] = animation.frames[0];
  PreviewOptions options;
  options.frames = 3;
  options.width = 300;
  options.height = 100;
  const Image plain = render_contact_sheet(animation, options);
  options.compare_linear = true;
  const Image compared = render_contact_sheet(animation, options);
  EXPECT_GT(drawn_pixels(compared, 100, 200), drawn_pixels(plain, 100, 200));
}

TEST(PreviewRender, ReadsBackTheFramesOfAWrittenAnimation) {
  const MeshFile source = make_mesh_file("box.obj", unit_box());
  std::vector<std::vector<Vec3>> frames = sliding_box(4).frames;
  const std::string path = temp_dir() + "/preview_sliding_box.glb";
  write_gltf_animation(path, source, frames, GltfAnimationOptions{});
  ASSERT_TRUE(passes_gltf_validator(path));
  const AnimationFrames read = read_animation_frames(path);
  ASSERT_EQ(read.frames.size(), 4u);
  EXPECT_EQ(read.triangles.size(), unit_box().triangles.size());
  for (size_t k = 0; k < 4; ++k)
    for (size_t v = 0; v < frames[k].size(); ++v)
      EXPECT_NEAR((read.frames[k][v] - frames[k][v]).norm(), 0, 1e-6) << "frame " << k;
}

TEST(PreviewRender, WritesAPngOfTheImageSize) {
  PreviewOptions options;
  options.frames = 2;
  options.width = 123;
  options.height = 45;
  const std::string path = temp_dir() + "/preview_sheet.png";
  write_png(path, render_contact_sheet(sliding_box(2), options));
  std::ifstream in(path, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  auto be32 = [&](size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) |
           (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) |
           static_cast<unsigned char>(bytes[at + 3]);
  };
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(be32(16), 123u);
  EXPECT_EQ(be32(20), 45u);
}

TEST(PreviewRender, UnreadableAnimationIsAnInputError) {
  EXPECT_THROW(read_animation_frames(temp_dir() + "/no_such_animation.glb"), InputError);
  EXPECT_THROW(read_animation_frames(write_temp_file("preview_bad.glb", "not a glb")), InputError);
}

}  // namespace
}  // namespace shellmorph
