#include "keyframes.h"

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "errors.h"
#include "mesh_check.h"
#include "mesh_io.h"
#include "parallel.h"
#include "pins.h"
#include "validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>

namespace shellmorph {
namespace {

std::string count_of(long long count, const std::string& one, const std::string& many) {
  return std::to_string(count) + " " + (count == 1 ? one : many);
}

//! Open components: no volume term; boundary edges: no bending.
void note_open(const MeshFile& file, const MeshFindings& f, bool volume_requested,
               std::vector<std::string>& notes) {
  const int open = f.components - f.closed_components;
  if (!f.surface_built || open == 0) return;
  const std::string what = open == f.components
                               ? "open surface (" +
                                     count_of(f.boundary_loops, "boundary loop", "boundary loops") +
                                     "): no volume term"
                               : count_of(open, "open component", "open components") + " of " +
                                     std::to_string(f.components) + " (" +
                                     count_of(f.boundary_loops, "boundary loop", "boundary loops") +
                                     "): no volume term for them";
  notes.push_back(std::string(volume_requested ? "warning: " : "note: ") + file.path + ": " + what +
                  ", no bending across boundary edges" +
                  (volume_requested ? "; --volume applies to closed components only" : ""));
}

void note_components(const MeshFile& file, const MeshFindings& f, std::vector<std::string>& notes) {
  if (f.components <= 1 || f.closed_components == 0) return;
  notes.push_back("note: " + file.path + ": " + std::to_string(f.components) +
                  " connected components (" + std::to_string(f.closed_components) +
                  " closed): one volume term per closed component");
}

void note_inward(const MeshFile& file, const MeshFindings& f, std::vector<std::string>& notes) {
  const int inward = f.inward_components();
  if (inward == 0) return;
  const std::string which = inward == static_cast<int>(f.closed_volumes.size())
                                ? "closed surface is"
                                : count_of(inward, "closed component is", "closed components are");
  notes.push_back("note: " + file.path + ": " + which +
                  " oriented inward (faces clockwise seen from outside): fine, the volume term "
                  "works with the volume's magnitude");
}

//! A component inside out in one keyframe only: its volume target passes
//! through zero on the way.
void note_sign_change(const MeshFile& source, const MeshFindings& a, const MeshFile& target,
                      const MeshFindings& b, std::vector<std::string>& notes) {
  if (a.closed_volumes.size() != b.closed_volumes.size()) return;
  for (std::size_t c = 0; c < a.closed_volumes.size(); ++c) {
    if (a.closed_volumes[c] * b.closed_volumes[c] >= 0) continue;
    notes.push_back("warning: " + target.path + ": closed component " + std::to_string(c) +
                    " is inside out relative to " + source.path +
                    " (its volume changes sign): the volume target passes through zero");
    return;  // once
  }
}

void note_vertices(const MeshFile& file, const MeshFindings& f, std::vector<std::string>& notes) {
  if (f.unreferenced_vertices.count > 0) {
    notes.push_back(
        "warning: " + file.path + ": " +
        count_of(f.unreferenced_vertices.count, "vertex is", "vertices are") +
        " on no face (first: vertex " + std::to_string(f.unreferenced_vertices.first) +
        "): left out of the solve and carried through to the output, moving linearly between "
        "the keyframes");
  }
  if (f.near_duplicate_vertices > 0) {
    char fraction[32];
    std::snprintf(fraction, sizeof fraction, "%g", kNearDuplicate);
    notes.push_back("note: " + file.path + ": " +
                    count_of(f.near_duplicate_vertices, "vertex is", "vertices are") +
                    " closer than " + fraction +
                    " of the bounding-box diagonal to another vertex without being at the same "
                    "position: not welded, so the surface is not joined there");
  }
}

void note_self_intersections(const MeshFile& file, const MeshFindings& f,
                             std::vector<std::string>& notes) {
  if (f.self_intersections == 0) return;
  notes.push_back("warning: " + file.path + ": surface intersects itself (" +
                  count_of(f.self_intersections, "pair of faces", "pairs of faces") +
                  ", first faces " + std::to_string(f.first_intersection.first) + " and " +
                  std::to_string(f.first_intersection.second) +
                  "): the solve does not prevent it, check the frames");
}

}  // namespace

MeshFile load_keyframe(const std::string& path, const MeshFile* reference,
                       const MeshSelection& selection) {
  MeshFile file = read_mesh(path, selection);
  validate_mesh(file);
  if (reference != nullptr) check_same_connectivity(*reference, file);
  return file;
}

std::vector<std::string> keyframe_notes(const MeshFile& source, const MeshFile& target,
                                        bool volume_requested, int threads) {
  MeshFindings a, b;
  std::exception_ptr source_failure, target_failure;
  run_side_by_side(
      threads > 1, [&] { source_failure = exception_of([&] { a = inspect_mesh(source); }); },
      [&] { target_failure = exception_of([&] { b = inspect_mesh(target); }); });
#ifdef __GLIBC__
  // The helper thread's malloc arena keeps what its inspection freed: 88 MB
  // on the 100k-vertex tube, which the solve after it cannot reuse (peak RSS
  // 1,797 instead of 1,709 MB; returned, 1,681).
  if (threads > 1) malloc_trim(0);
#endif
  if (source_failure) std::rethrow_exception(source_failure);
  if (target_failure) std::rethrow_exception(target_failure);
  std::vector<std::string> notes;
  // Connectivity is shared, so these are said once, of the source.
  note_open(source, a, volume_requested, notes);
  note_components(source, a, notes);
  note_vertices(source, a, notes);
  note_inward(source, a, notes);
  note_sign_change(source, a, target, b, notes);
  note_self_intersections(source, a, notes);
  note_self_intersections(target, b, notes);
  return notes;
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

std::vector<Handle> load_handles(const std::string& path, const MeshFile& mesh) {
  std::map<int, Handle> by_welded;  // welded vertex -> its first handle (file numbering)
  for (const Handle& h : read_handle_list(path, static_cast<int>(mesh.file_positions.size()))) {
    const auto [at, added] = by_welded.emplace(mesh.welded_index[h.vertex], h);
    if (!added && at->second.position != h.position) {
      throw InputError(path + ": vertices " + std::to_string(at->second.vertex) + " and " +
                       std::to_string(h.vertex) + " of " + mesh.path +
                       " are one point of the surface but are given different positions "
                       "(expected the same position, or one of them)");
    }
  }
  std::vector<Handle> welded;
  for (const auto& [w, h] : by_welded) welded.push_back({w, h.position});
  return welded;
}

}  // namespace shellmorph
