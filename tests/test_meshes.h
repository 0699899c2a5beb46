// Tiny procedural meshes and temp files for tests. Meshes are closed and
// outward (counter-clockwise seen from outside) unless said otherwise.
#pragma once

#include <gtest/gtest.h>

#include <exception>
#include <string>
#include <vector>

#include "mesh.h"

namespace shellmorph {

//! The unit cube [0, 1]³: 8 vertices, 12 triangles.
TriangleMesh unit_box();

//! The unit cube [0, 1]³ with each face an n x n grid of squares, each split
//! into two triangles: 6n² + 2 vertices.
TriangleMesh grid_box(int n);

//! The tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1): 4 vertices, 4 triangles.
TriangleMesh tetrahedron();

//! The largest distance between corresponding points of a and b.
double largest_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b);

//! Writes `contents` (any bytes) to `name` inside a directory private to this
//! test process and returns the file's path.
//! \throw std::runtime_error if the file cannot be written.
std::string write_temp_file(const std::string& name, const std::string& contents);

//! The directory write_temp_file writes into (created on first use, removed
//! with its contents when the test process exits).
std::string temp_dir();

//! Expects `f` to throw an E (or a subclass of E) whose what() contains
//! every one of `parts`; any other outcome is a test failure.
template <typename E, typename F>
void expect_error_containing(F f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one containing '" << parts.front() << "'";
  } catch (const E& error) {
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(error.what()).find(part), std::string::npos)
          << "message: " << error.what() << "\nmissing: " << part;
    }
  } catch (const std::exception& error) {
    ADD_FAILURE() << "wrong exception type, message: " << error.what();
  }
}

}  // namespace shellmorph
