// Test helper: runs the Khronos glTF-Validator (tests/validate_gltf.js) on a
// written file.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace shellmorph {

//! Success if the validator reports zero errors for `path`; the validator's
//! report (counts, every error and warning) is the message either way. Fails,
//! never skips, when node or the validator is missing.
::testing::AssertionResult passes_gltf_validator(const std::string& path);

}  // namespace shellmorph
