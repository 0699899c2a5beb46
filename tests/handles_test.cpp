// Handle files: what parses, and what each error says.

#include "handles.h"

#include "errors.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

namespace shellmorph {
namespace {

TEST(Handles, ParsesLinesCommentsCommasAndSortsByVertex) {
  const std::vector<Handle> handles = parse_handle_list(
      "# drag the tip\n\n5 1.5 0 1  # corner\n1, 1.5e0, 0, 0\r\n  3\t1.5 1 -0\n", "h.txt", 8);
  ASSERT_EQ(handles.size(), 3u);
  EXPECT_EQ(handles[0].vertex, 1);
  EXPECT_EQ(handles[0].position, Vec3(1.5, 0, 0));
  EXPECT_EQ(handles[1].vertex, 3);
  EXPECT_EQ(handles[1].position, Vec3(1.5, 1, 0));
  EXPECT_EQ(handles[2].vertex, 5);
  EXPECT_EQ(handles[2].position, Vec3(1.5, 0, 1));
}

TEST(Handles, ErrorsNameFileLineAndExpectation) {
  auto parse = [](const std::string& text) {
    return [text] { parse_handle_list(text, "h.txt", 8); };
  };
  expect_error_containing<InputError>(parse("1 0 0\n"),
                                      {"h.txt:1:", "expected INDEX X Y Z (got 3 fields)"});
  expect_error_containing<InputError>(parse("\n1 0 0 0 0\n"), {"h.txt:2:", "got 5 fields"});
  expect_error_containing<InputError>(parse("-1 0 0 0\n"),
                                      {"h.txt:1:", "'-1' is not a vertex index"});
  expect_error_containing<InputError>(parse("x 0 0 0\n"), {"'x' is not a vertex index"});
  expect_error_containing<InputError>(parse("8 0 0 0\n"),
                                      {"vertex 8 out of range (mesh has 8 vertices)"});
  expect_error_containing<InputError>(parse("99999999999999999999 0 0 0\n"), {"out of range"});
  expect_error_containing<InputError>(parse("1 0 inf 0\n"),
                                      {"'inf' is not a coordinate (expected a finite number)"});
  expect_error_containing<InputError>(parse("1 0 1e999 0\n"), {"'1e999' is not a coordinate"});
  expect_error_containing<InputError>(parse("1 0 0 0z\n"), {"'0z' is not a coordinate"});
  expect_error_containing<InputError>(parse("1 0 0 0\n2 0 0 0\n1 1 1 1\n"),
                                      {"h.txt:3:", "vertex 1 is given twice (first on line 1)"});
  expect_error_containing<InputError>(
      parse("# nothing\n\n"), {"h.txt: no handles (expected at least one line INDEX X Y Z)"});
  expect_error_containing<InputError>(parse("1 0 \x01\xff 0\n"),
                                      {"'\\x01\\xff' is not a coordinate"});
}

TEST(Handles, ReadingAMissingFileNamesIt) {
  expect_error_containing<InputError>(
      [] { read_handle_list(temp_dir() + "/no_such_handles.txt", 8); },
      {"no_such_handles.txt: cannot open (No such file or directory)"});
}

}  // namespace
}  // namespace shellmorph
