// shellmorph check FILE... [--json]

#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "errors.h"
#include "mesh_check.h"

namespace shellmorph::cli {
namespace {

const char* const kHelp =
    "usage: shellmorph check FILE... [--json]\n"
    "\n"
    "Reports, for each mesh file (OBJ, OFF, PLY, STL, glTF or GLB), what interpolate\n"
    "would make of it: closed or open (boundary loops), manifold, consistently\n"
    "oriented, outward or inward (closed components), self-intersections, degenerate\n"
    "faces, duplicated and near-duplicate vertices, unreferenced vertices, connected\n"
    "components; with several files, whether each has the first file's connectivity\n"
    "(so that the pair can be interpolated). Face and vertex numbers are the file's\n"
    "own, counted from 0.\n"
    "\n"
    "options:\n"
    "  --json         one JSON document on stdout instead of the text report\n"
    "  -h, --help     this text\n"
    "\n"
    "exit codes: 0 every file is usable, 1 usage, 2 some file is not (it is named\n"
    "on stderr with the reason; the other files are still checked)\n";

std::string plural(long long count, const std::string& one, const std::string& many) {
  return std::to_string(count) + " " + (count == 1 ? one : many);
}

// ---------------------------------------------------------------------------
// Text

std::string orientation_text(const MeshFindings& f) {
  if (f.closed_volumes.empty()) return "";
  const int in = f.inward_components();
  const int out = f.outward_components();
  if (in == 0 && out == static_cast<int>(f.closed_volumes.size())) return ", outward";
  if (out == 0 && in == static_cast<int>(f.closed_volumes.size())) return ", inward";
  return ", " + std::to_string(out) + " closed component(s) outward, " + std::to_string(in) +
         " inward";
}

std::string edge_text(const EdgesAndFirst& edges) {
  return "first (" + std::to_string(edges.first.first) + ", " + std::to_string(edges.first.second) +
         ")";
}

void print_shape(const MeshFindings& f) {
  std::printf("  %s, %s (%s); %s after welding\n",
              plural(f.file_vertices, "vertex", "vertices").c_str(),
              plural(f.file_faces, "face", "faces").c_str(),
              plural(f.triangles, "triangle", "triangles").c_str(),
              plural(f.vertices, "vertex", "vertices").c_str());
  if (f.surface_built) {
    std::printf("  %s (%s); %s, %d closed\n", f.closed() ? "closed" : "open",
                plural(f.boundary_loops, "boundary loop", "boundary loops").c_str(),
                plural(f.components, "connected component", "connected components").c_str(),
                f.closed_components);
  } else {
    std::printf(
        "  no surface could be built: boundary, components and self-intersections "
        "not checked\n");
  }
}

void print_structure(const MeshFindings& f) {
  std::string manifold = f.manifold() ? "manifold" : "NOT manifold";
  if (f.non_manifold_edges.count > 0)
    manifold += ": " + plural(f.non_manifold_edges.count, "edge", "edges") +
                " on more than two faces, " + edge_text(f.non_manifold_edges);
  if (f.non_manifold_vertices.count > 0)
    manifold += std::string(f.non_manifold_edges.count > 0 ? ";" : ":") + " " +
                plural(f.non_manifold_vertices.count, "vertex", "vertices") +
                " whose faces form several fans, first " +
                std::to_string(f.non_manifold_vertices.first);
  std::string orientation =
      f.consistently_oriented()
          ? "consistently oriented"
          : "NOT consistently oriented: " + plural(f.inconsistent_edges.count, "edge", "edges") +
                " with both faces running the same "
                "way, " +
                edge_text(f.inconsistent_edges);
  std::printf("  %s; %s%s\n", manifold.c_str(), orientation.c_str(),
              f.consistently_oriented() ? orientation_text(f).c_str() : "");
}

void print_faults(const MeshFindings& f) {
  if (!f.intersections_checked) {
    std::printf("  self-intersections: not checked (not a manifold surface)\n");
  } else if (f.self_intersections == 0) {
    std::printf("  self-intersections: none\n");
  } else {
    std::printf("  self-intersections: %s, first faces %d and %d\n",
                plural(f.self_intersections, "pair of faces", "pairs of faces").c_str(),
                f.first_intersection.first, f.first_intersection.second);
  }
  if (f.degenerate_faces.count == 0)
    std::printf("  degenerate faces: none\n");
  else
    std::printf("  degenerate faces: %lld, first face %d\n", f.degenerate_faces.count,
                f.degenerate_faces.first);
  std::printf(
      "  duplicated vertices: %d welded (bit-identical), %d near-duplicate (closer than "
      "%g of the bounding-box diagonal, not welded)\n",
      f.duplicated_vertices, f.near_duplicate_vertices, kNearDuplicate);
  if (f.unreferenced_vertices.count == 0)
    std::printf("  unreferenced vertices: none\n");
  else
    std::printf(
        "  unreferenced vertices: %lld, first vertex %d (interpolate moves them "
        "linearly)\n",
        f.unreferenced_vertices.count, f.unreferenced_vertices.first);
}

void print_text(const std::vector<FileCheck>& checks) {
  for (std::size_t i = 0; i < checks.size(); ++i) {
    const FileCheck& c = checks[i];
    std::string verdict = c.usable() ? "usable" : "NOT usable";
    if (c.connectivity_checked)
      verdict += c.connectivity_problem.empty() ? "; same connectivity as " + checks[0].path
                                                : "; connectivity differs from " + checks[0].path;
    std::printf("%s: %s\n", c.path.c_str(), verdict.c_str());
    if (!c.problem.empty()) std::printf("  problem: %s\n", c.problem.c_str());
    if (!c.connectivity_problem.empty())
      std::printf("  connectivity: %s\n", c.connectivity_problem.c_str());
    if (!c.loaded) continue;
    print_shape(c.findings);
    print_structure(c.findings);
    print_faults(c.findings);
  }
}

// ---------------------------------------------------------------------------
// JSON

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
      out += escaped;
    } else {
      out += ch;  // UTF-8 passes through; other bytes are the path's own
    }
  }
  return out + "\"";
}

std::string json_bool(bool value) { return value ? "true" : "false"; }

std::string json_first(const FirstAndCount& item) {
  return "{\"count\":" + std::to_string(item.count) +
         ",\"first\":" + (item.count > 0 ? std::to_string(item.first) : "null") + "}";
}

std::string json_edges(const EdgesAndFirst& edges) {
  return "{\"count\":" + std::to_string(edges.count) + ",\"first\":" +
         (edges.count > 0 ? "[" + std::to_string(edges.first.first) + "," +
                                std::to_string(edges.first.second) + "]"
                          : std::string("null")) +
         "}";
}

std::string json_orientation(const MeshFindings& f) {
  if (!f.consistently_oriented() || f.closed_volumes.empty()) return "null";
  const int n = static_cast<int>(f.closed_volumes.size());
  if (f.outward_components() == n) return "\"outward\"";
  if (f.inward_components() == n) return "\"inward\"";
  return "\"mixed\"";
}

std::string json_surface(const MeshFindings& f) {
  if (!f.surface_built)
    return "\"closed\":null,\"boundary_loops\":null,\"components\":null,"
           "\"closed_components\":null,";
  return "\"closed\":" + json_bool(f.closed()) +
         ",\"boundary_loops\":" + std::to_string(f.boundary_loops) +
         ",\"components\":" + std::to_string(f.components) +
         ",\"closed_components\":" + std::to_string(f.closed_components) + ",";
}

std::string json_intersections(const MeshFindings& f) {
  if (!f.intersections_checked) return "null";
  std::string first = "null";
  if (f.self_intersections > 0)
    first = "[" + std::to_string(f.first_intersection.first) + "," +
            std::to_string(f.first_intersection.second) + "]";
  return "{\"count\":" + std::to_string(f.self_intersections) + ",\"first\":" + first + "}";
}

std::string json_findings(const MeshFindings& f) {
  return "\"vertices\":" + std::to_string(f.file_vertices) +
         ",\"faces\":" + std::to_string(f.file_faces) +
         ",\"triangles\":" + std::to_string(f.triangles) +
         ",\"welded_vertices\":" + std::to_string(f.vertices) + "," + json_surface(f) +
         "\"manifold\":" + json_bool(f.manifold()) +
         ",\"non_manifold_edges\":" + json_edges(f.non_manifold_edges) +
         ",\"non_manifold_vertices\":" + json_first(f.non_manifold_vertices) +
         ",\"consistently_oriented\":" + json_bool(f.consistently_oriented()) +
         ",\"inconsistent_edges\":" + json_edges(f.inconsistent_edges) +
         ",\"orientation\":" + json_orientation(f) +
         ",\"inward_components\":" + std::to_string(f.inward_components()) +
         ",\"self_intersections\":" + json_intersections(f) +
         ",\"degenerate_faces\":" + json_first(f.degenerate_faces) +
         ",\"duplicated_vertices\":" + std::to_string(f.duplicated_vertices) +
         ",\"near_duplicate_vertices\":" + std::to_string(f.near_duplicate_vertices) +
         ",\"unreferenced_vertices\":" + json_first(f.unreferenced_vertices);
}

void print_json(const std::vector<FileCheck>& checks, bool all_usable) {
  std::string out = "{\"usable\":" + json_bool(all_usable) + ",\"files\":[";
  for (std::size_t i = 0; i < checks.size(); ++i) {
    const FileCheck& c = checks[i];
    out += std::string(i > 0 ? "," : "") + "{\"path\":" + quoted(c.path) +
           ",\"loaded\":" + json_bool(c.loaded) + ",\"usable\":" + json_bool(c.usable()) +
           ",\"problem\":" + (c.problem.empty() ? "null" : quoted(c.problem));
    out += ",\"same_connectivity_as_first\":" +
           (c.connectivity_checked ? json_bool(c.connectivity_problem.empty()) : "null");
    if (!c.connectivity_problem.empty())
      out += ",\"connectivity_problem\":" + quoted(c.connectivity_problem);
    if (c.loaded) out += "," + json_findings(c.findings);
    out += "}";
  }
  out += "]}\n";
  std::fputs(out.c_str(), stdout);
}

}  // namespace

int run_check(const std::vector<std::string>& args) {
  OptionReader reader(args);
  std::vector<std::string> files;
  bool json = false;
  while (!reader.done()) {
    if (!reader.at_option()) {
      files.push_back(reader.positional());
    } else if (reader.flag("--help", "-h")) {
      std::printf("%s", kHelp);
      return 0;
    } else if (reader.flag("--json")) {
      json = true;
    } else {
      reader.reject("check");
    }
  }
  if (files.empty())
    throw UsageError("check takes at least one FILE (see 'shellmorph check --help')");
  const std::vector<FileCheck> checks = check_files(files);
  bool all_usable = true;
  for (const FileCheck& c : checks) all_usable = all_usable && c.usable();
  if (json)
    print_json(checks, all_usable);
  else
    print_text(checks);
  std::fflush(stdout);
  // The reasons also go to stderr, as errors, for pipelines that read only that.
  for (const FileCheck& c : checks) {
    if (!c.problem.empty()) std::fprintf(stderr, "error: %s\n", c.problem.c_str());
    if (!c.connectivity_problem.empty())
      std::fprintf(stderr, "error: %s\n", c.connectivity_problem.c_str());
  }
  return all_usable ? 0 : 2;
}

}  // namespace shellmorph::cli
