// Golden-file comparison of two glTF/GLB files (DESIGN.md §4, "golden-file
// tests"): same JSON structure apart from number formatting and storage
// layout, every accessor decoded and compared within a tolerance.
#pragma once

#include <string>
#include <vector>

namespace shellmorph {

struct CompareOptions {
  //! Numbers x, y match when |x - y| <= max(tolerance * max(|x|, |y|),
  //! absolute). Both 0 (the default): exactly equal.
  double tolerance = 0;
  double absolute = 0;   //!< the absolute floor of that bound
  int max_reports = 10;  //!< differences described in `differences`
};

struct CompareResult {
  //! The first max_reports differences in the order found (JSON first, in
  //! document order; then accessors by index, elements in order), one line
  //! each: where (JSON pointer, or accessor, its role, element, component),
  //! both values, and for numbers the difference and the allowed bound.
  std::vector<std::string> differences;
  long long json_differences = 0;    //!< JSON members and values that differ
  long long data_differences = 0;    //!< accessor components and images that differ
  long long accessors_compared = 0;  //!< accessors decoded in both files
  long long values_compared = 0;     //!< accessor components compared
  long long images_compared = 0;     //!< images compared byte for byte

  bool equal() const { return json_differences == 0 && data_differences == 0; }
};

//! Compares glTF files `a` and `b` (.gltf with embedded or external buffers,
//! or .glb; either kind against either).
//!
//! The JSON trees must have the same members, array lengths and values;
//! numbers are compared by value (integers exactly, others within the
//! tolerance), so "1.0", "1" and "1e0" match. Storage layout is not compared:
//! `buffers`, `bufferViews`, the `bufferView`/`byteOffset`/`sparse` members
//! of accessors and the `bufferView`/`uri`/`mimeType` of images may differ
//! (so a .gltf with a data URI matches the .glb of the same content, and a
//! sparse accessor matches the dense one with the same values); instead,
//! every accessor is decoded (strides, normalization, sparse substitution)
//! and its components compared, and every image's bytes compared exactly.
//! `asset.generator` is not compared either, so a new shellmorph version
//! does not invalidate golden files by its name alone.
//! \throw InputError naming the file for a file that cannot be read, is not
//!        glTF 2.0 JSON or GLB, or has accessors outside their buffers.
CompareResult compare_gltf_files(const std::string& a, const std::string& b,
                                 const CompareOptions& options);

}  // namespace shellmorph
