#include "gltf_compare.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <charconv>
#include <cstring>
#include <string>
#include <vector>

#include "errors.h"
#include "gltf_accessor.h"
#include "gltf_validator.h"
#include "gltf_writer.h"
#include "mesh_io.h"
#include "output_files.h"
#include "test_meshes.h"

namespace shellmorph {
namespace {

using Frames = std::vector<std::vector<Vec3>>;

constexpr int kFrames = 5;

//! The unit box, stretched a little more in every frame (no vertex stays put,
//! so every target is dense).
Frames stretching(const MeshFile& box, int frames) {
  Frames result(frames);
  for (int k = 0; k < frames; ++k) {
    for (const Vec3& p : box.mesh.positions) {
      result[k].push_back(p + 0.1 * k * Vec3(p.x() + 0.5, 0.3 * p.y() + 0.25, 0.2 * p.z() + 0.125));
    }
  }
  return result;
}

std::string write_box_animation(const std::string& name, int frames = kFrames) {
  const MeshFile box = make_mesh_file("box.obj", unit_box());
  const std::string path = temp_dir() + "/" + name;
  write_gltf_animation(path, box, stretching(box, frames), {});
  EXPECT_TRUE(passes_gltf_validator(path));
  return path;
}

tinygltf::Model load(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string error, warning;
  const bool binary = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
  const bool loaded = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                             : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  EXPECT_TRUE(loaded) << error;
  return model;
}

//! Writes `model` as a .glb with tinygltf itself: compact JSON, another
//! layout, the same content.
std::string save(tinygltf::Model& model, const std::string& name) {
  const std::string path = temp_dir() + "/" + name;
  tinygltf::TinyGLTF writer;
  EXPECT_TRUE(writer.WriteGltfSceneToFile(&model, path, false, true, false, true));
  EXPECT_TRUE(passes_gltf_validator(path));
  return path;
}

//! Component `component` of element `element` of a dense float accessor.
float& float_at(tinygltf::Model& model, int accessor_index, size_t element, int component) {
  const tinygltf::Accessor& accessor = model.accessors.at(accessor_index);
  const tinygltf::BufferView& view = model.bufferViews.at(accessor.bufferView);
  unsigned char* bytes = model.buffers.at(view.buffer).data.data() + view.byteOffset +
                         accessor.byteOffset +
                         4 * (element * component_count(accessor.type) + component);
  return *reinterpret_cast<float*>(bytes);
}

std::string shortest(double value) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof(buffer), value).ptr);
}

TEST(GltfCompare, TheSameAnimationAsGlbAndGltfIsEqual) {
  const std::string glb = write_box_animation("same.glb");
  const std::string gltf = write_box_animation("same.gltf");
  const CompareResult result = compare_gltf_files(glb, gltf, {});
  EXPECT_TRUE(result.equal());
  EXPECT_TRUE(result.differences.empty());
  EXPECT_EQ(result.accessors_compared, static_cast<long long>(load(glb).accessors.size()));
  EXPECT_GT(result.values_compared, 100);
}

TEST(GltfCompare, NumberFormattingAndStorageLayoutDoNotCount) {
  const std::string ours = write_box_animation("layout.gltf");
  tinygltf::Model model = load(ours);
  const std::string theirs = save(model, "layout_tinygltf.glb");  // compact, other views
  EXPECT_TRUE(compare_gltf_files(ours, theirs, {}).equal());
}

TEST(GltfCompare, OneFloatDifferenceIsReportedPrecisely) {
  const std::string original = write_box_animation("one_float.glb");
  tinygltf::Model model = load(original);
  const int accessor = model.meshes[0].primitives[0].targets.at(1).at("POSITION");
  const tinygltf::Accessor& info = model.accessors[accessor];
  float& value = float_at(model, accessor, 5, 1);
  const float before = value;
  // Halfway to the bound, so min and max stay as they are.
  value = static_cast<float>(
      (before + (info.maxValues[1] > before ? info.maxValues[1] : info.minValues[1])) / 2);
  const float after = value;
  ASSERT_NE(before, after);
  const std::string changed = save(model, "one_float_changed.glb");

  const CompareResult result = compare_gltf_files(original, changed, {});
  EXPECT_FALSE(result.equal());
  EXPECT_EQ(result.json_differences, 0);
  EXPECT_EQ(result.data_differences, 1);
  ASSERT_EQ(result.differences.size(), 1u);
  const std::string expected =
      "accessor " + std::to_string(accessor) +
      " (mesh 0 primitive 0 target 1 POSITION) element 5 y: " + shortest(before) + " vs " +
      shortest(after) + " (difference ";
  EXPECT_EQ(result.differences[0].rfind(expected, 0), 0u) << result.differences[0];
  EXPECT_NE(result.differences[0].find(", allowed 0)"), std::string::npos) << result.differences[0];
}

TEST(GltfCompare, StructuralDifferencesNameTheJsonPointer) {
  const std::string original = write_box_animation("structure.glb");
  tinygltf::Model model = load(original);
  model.nodes[0].name = "renamed";
  model.meshes[0].weights.clear();
  const std::string changed = save(model, "structure_changed.glb");
  const CompareResult result = compare_gltf_files(original, changed, {});
  EXPECT_EQ(result.json_differences, 2);
  EXPECT_EQ(result.data_differences, 0);
  EXPECT_EQ(result.differences,
            (std::vector<std::string>{"/meshes/0/weights: only in " + original + " (an array of 4)",
                                      "/nodes/0/name: \"box\" vs \"renamed\""}));
}

TEST(GltfCompare, ADifferentNumberOfFramesIsAStructuralDifference) {
  const CompareResult result = compare_gltf_files(write_box_animation("five.glb", 5),
                                                  write_box_animation("four.glb", 4), {});
  EXPECT_FALSE(result.equal());
  ASSERT_FALSE(result.differences.empty());
  EXPECT_EQ(result.differences[0], "/accessors: 13 elements vs 11");
}

TEST(GltfCompare, ToleranceBoundsAreInclusiveRelativeAndAbsolute) {
  // Frame 1's weight of target 0: 1 in the original, 1 - 2^-10 in the copy.
  // No JSON member depends on it, so only the data differs.
  const std::string original = write_box_animation("bound.glb");
  tinygltf::Model model = load(original);
  float_at(model, model.animations[0].samplers[0].output, kFrames - 1, 0) = 1.0f - 1.0f / 1024;
  const std::string changed = save(model, "bound_changed.glb");
  const auto equal_with = [&](double tolerance, double absolute) {
    CompareOptions options;
    options.tolerance = tolerance;
    options.absolute = absolute;
    return compare_gltf_files(original, changed, options).equal();
  };
  EXPECT_FALSE(equal_with(0, 0));
  EXPECT_TRUE(equal_with(1.0 / 1024, 0));  // |x - y| = 2^-10 * max(|x|, |y|) exactly
  EXPECT_FALSE(equal_with(0.0009765, 0));
  EXPECT_TRUE(equal_with(0, 1.0 / 1024));  // the floor, exactly
  EXPECT_FALSE(equal_with(0, 0.0009765));
  EXPECT_TRUE(equal_with(0.0009765, 1.0 / 1024));  // either bound suffices
}

TEST(GltfCompare, ReportsAreCappedButCountsAreNot) {
  CompareOptions options;
  options.max_reports = 3;
  const CompareResult result = compare_gltf_files(write_box_animation("cap_a.glb", 5),
                                                  write_box_animation("cap_b.glb", 4), options);
  EXPECT_EQ(result.differences.size(), 3u);
  EXPECT_GT(result.json_differences, 3);
}

TEST(GltfCompare, UnreadableFilesAreInputErrors) {
  const std::string good = write_box_animation("good.glb");
  expect_error_containing<InputError>(
      [&] { compare_gltf_files(good, temp_dir() + "/missing.glb", {}); },
      {temp_dir() + "/missing.glb: cannot open (No such file or directory)"});
  const std::string text = write_temp_file("text.gltf", "{\"asset\": {\"version\": \"2.0\"},\n ]");
  expect_error_containing<InputError>([&] { compare_gltf_files(text, good, {}); },
                                      {text + ": JSON line 2: "});
  const std::string cut = write_temp_file("cut.glb", std::string("glTF\x02\0\0\0", 8));
  expect_error_containing<InputError>([&] { compare_gltf_files(good, cut, {}); },
                                      {cut + ": not a GLB version 2 file"});
}

// ---------------------------------------------------------------------------
// The command line.

CommandRun run_compare(const std::vector<std::string>& arguments) {
  std::vector<std::string> all = {"compare"};
  all.insert(all.end(), arguments.begin(), arguments.end());
  return run_shellmorph(all);
}

TEST(GltfCompareCli, ExitCodesAndReport) {
  const std::string a = write_box_animation("cli_a.glb");
  const std::string b = write_box_animation("cli_b.gltf");
  const std::string c = write_box_animation("cli_c.glb", 4);

  CommandRun equal = run_compare({a, b});
  EXPECT_EQ(equal.exit_code, 0);
  EXPECT_EQ(equal.out.rfind("equal: " + a + " and " + b + " match (13 accessors", 0), 0u)
      << equal.out;
  EXPECT_EQ(equal.err, "");

  CommandRun different =
      run_compare({a, c, "--tolerance", "1e-5", "--absolute", "1e-6", "--max-reports", "2"});
  EXPECT_EQ(different.exit_code, 1);
  EXPECT_NE(different.out.find("different: " + a + " and " + c + " differ in "), std::string::npos)
      << different.out;
  EXPECT_NE(different.out.find("tolerance 1e-05 relative, 1e-06 absolute); the first 2:\n"
                               "  /accessors: 13 elements vs 11\n"),
            std::string::npos)
      << different.out;
  EXPECT_EQ(different.err, "");

  CommandRun missing = run_compare({a, temp_dir() + "/nothing.glb"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.out, "");
  EXPECT_NE(missing.err.find("error: "), std::string::npos);

  CommandRun usage = run_compare({a, "--tolerance"});  // 1 would mean "different"
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_NE(usage.err.find("error: --tolerance: missing value"), std::string::npos) << usage.err;
}

}  // namespace
}  // namespace shellmorph
