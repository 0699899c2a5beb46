// libFuzzer entry point for the mesh readers (read_mesh) and what interpolate
// and check run on a mesh that reads: validate_mesh and inspect_mesh. Any
// bytes give a MeshFile or a shellmorph::InputError, never a crash, a hang,
// a huge allocation or another exception.
//
// Input: one byte choosing the format (its value modulo 6: obj, off, ply, stl,
// gltf, glb), then the file's bytes. read_mesh takes a path, so the bytes go
// to a temporary file with that extension.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "errors.h"
#include "mesh_check.h"
#include "mesh_io.h"
#include "validation.h"

namespace {

const char* const kExtensions[] = {".obj", ".off", ".ply", ".stl", ".gltf", ".glb"};

std::string temp_path(const char* extension) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr ? dir : "/tmp") + "/shellmorph-fuzz-" +
         std::to_string(::getpid()) + extension;
}

bool write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return false;
  const bool written = std::fwrite(data, 1, size, file) == size;
  return std::fclose(file) == 0 && written;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string path = temp_path(kExtensions[data[0] % 6]);
  if (!write_file(path, data + 1, size - 1)) std::abort();  // the harness, not the reader
  try {
    const shellmorph::MeshFile file = shellmorph::read_mesh(path);
    // read_mesh's promises, relied on by everything after it.
    if (file.welded_index.size() != file.file_positions.size()) std::abort();
    if (file.source_face.size() != file.mesh.triangles.size()) std::abort();
    shellmorph::inspect_mesh(file);
    shellmorph::validate_mesh(file);
  } catch (const shellmorph::InputError&) {
  }
  std::remove(path.c_str());
  return 0;
}
