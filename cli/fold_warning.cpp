#include "fold_warning.h"

#include "mesh_check.h"
#include "options.h"

namespace shellmorph::cli {

FoldWarning::FoldWarning(const std::vector<const TriangleMesh*>& keyframes,
                         const Stiffness& stiffness)
    : keyframes_(keyframes), stiffness_(stiffness), topology_(build_topology(*keyframes.front())) {}

int FoldWarning::add(const FrameReport& report, const std::vector<Vec3>& positions) {
  if (!counter_ || segment_ != report.segment) {
    segment_ = report.segment;
    counter_ = std::make_unique<FoldCounter>(
        topology_,
        std::vector<const std::vector<Vec3>*>{&keyframes_[report.segment]->positions,
                                              &keyframes_[report.segment + 1]->positions});
  }
  const int folded = counter_->count(positions);
  if (folded >= counter_->dent_threshold()) {
    dented_.push_back(report.frame);
    if (folded > most_) {
      most_ = folded;
      most_frame_ = report.frame;
    }
  }
  return folded;
}

namespace {

// "warning: frames 3-21 dent: up to 32 of the 480 interior edges (frame 5)
// bend the other way than in AGAINST; ADVICE", or for one "frame 5 dents: 32
// of ...": `numbers` the dented frames or steps, `most` the largest count, at
// `most_at`.
std::string dented_warning(const std::string& unit, const std::vector<int>& numbers, int most,
                           int most_at, std::size_t wedges, const std::string& against,
                           const std::string& advice) {
  const bool one = numbers.size() == 1;
  return "warning: " + unit + (one ? " " : "s ") + format_frame_list(numbers) +
         (one ? " dents: " : " dent: up to ") + std::to_string(most) + " of the " +
         std::to_string(wedges) + " interior edges" +
         (one ? "" : " (" + unit + " " + std::to_string(most_at) + ")") +
         " bend the other way than in " + against + "; " + advice;
}

}  // namespace

std::string FoldWarning::message() const {
  if (dented_.empty()) return "";
  return dented_warning("frame", dented_, most_, most_frame_, topology_.wedges.size(),
                        "both keyframes", dent_advice(stiffness_, topology_));
}

std::string crossing_warning(const std::string& unit, const std::vector<int>& numbers) {
  const bool one = numbers.size() == 1;
  return "warning: " + unit + (one ? " " : "s ") + format_frame_list(numbers) +
         (one ? " self-intersects" : " self-intersect") + " (the surface passes through itself)";
}

std::string dent_advice(const Stiffness& stiffness, const ShellTopology& topology) {
  const std::string bend =
      "a higher --bend (now " + format_number(stiffness.bend) + ") resists dents";
  if (stiffness.volume <= 0 || topology.closed_components.empty())
    return "the shell buckles; " + bend + "; THE ENERGY in man shellmorph says how much";
  return "the shell buckles, as a closed shape squashed at constant volume does. A lower "
         "--volume (now " +
         format_number(stiffness.volume) + ") lets the volume give, " + bend +
         "; THE ENERGY in man shellmorph says how much";
}

std::string deformation_dent_warning(const TriangleMesh& rest,
                                     const std::vector<const TriangleMesh*>& examples,
                                     const std::vector<std::vector<Vec3>>& frames,
                                     const Stiffness& stiffness) {
  const ShellTopology topology = build_topology(rest);
  std::vector<const std::vector<Vec3>*> shapes = {&rest.positions};
  for (const TriangleMesh* example : examples) shapes.push_back(&example->positions);
  const FoldCounter folds(topology, shapes);
  std::vector<int> dented;
  int most = 0, most_step = 0;
  for (size_t step = 1; step < frames.size(); ++step) {
    const int folded = folds.count(frames[step]);
    if (folded < folds.dent_threshold()) continue;
    dented.push_back(static_cast<int>(step));
    if (folded > most) {
      most = folded;
      most_step = static_cast<int>(step);
    }
  }
  if (dented.empty()) return "";
  const std::string against = "the rest shape and every example";
  const std::string advice = dent_advice(stiffness, topology);
  if (frames.size() == 2)
    return "warning: the deformed surface dents: " + std::to_string(most) + " of the " +
           std::to_string(topology.wedges.size()) + " interior edges bend the other way than in " +
           against + "; " + advice;
  return dented_warning("step", dented, most, most_step, topology.wedges.size(), against, advice);
}

}  // namespace shellmorph::cli
