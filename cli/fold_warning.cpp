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

std::string FoldWarning::message() const {
  if (dented_.empty()) return "";
  const bool one = dented_.size() == 1;
  return std::string("warning: ") + (one ? "frame " : "frames ") + format_frame_list(dented_) +
         (one ? " dents: " : " dent: ") + (one ? "" : "up to ") + std::to_string(most_) +
         " of the " + std::to_string(topology_.wedges.size()) + " interior edges" +
         (one ? "" : " (frame " + std::to_string(most_frame_) + ")") +
         " bend the other way than in both keyframes; " + dent_advice(stiffness_, topology_);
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
  const std::string edges = std::to_string(most) + " of the " +
                            std::to_string(topology.wedges.size()) + " interior edges";
  const std::string how = " bend the other way than in the rest shape and every example; " +
                          dent_advice(stiffness, topology);
  if (frames.size() == 2) return "warning: the deformed surface dents: " + edges + how;
  if (dented.size() == 1)
    return "warning: step " + std::to_string(most_step) + " dents: " + edges + how;
  return "warning: steps " + format_frame_list(dented) + " dent: up to " + edges + " (step " +
         std::to_string(most_step) + ")" + how;
}

}  // namespace shellmorph::cli
