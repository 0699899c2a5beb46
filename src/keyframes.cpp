#include "keyframes.h"

#include "mesh_io.h"
#include "pins.h"
#include "validation.h"

#include <algorithm>

namespace shellmorph {

MeshFile load_keyframe(const std::string& path, const MeshFile* reference) {
  MeshFile file = read_mesh(path);
  validate_mesh(file);
  if (reference != nullptr) check_same_connectivity(*reference, file);
  return file;
}

std::vector<int> load_pins(const std::vector<std::string>& paths, const MeshFile& mesh) {
  std::vector<int> pins;
  for (const std::string& path : paths) {
    for (int v : read_pin_list(path, static_cast<int>(mesh.file_positions.size())))
      pins.push_back(mesh.welded_index[v]);
  }
  std::sort(pins.begin(), pins.end());
  pins.erase(std::unique(pins.begin(), pins.end()), pins.end());
  return pins;
}

}  // namespace shellmorph
