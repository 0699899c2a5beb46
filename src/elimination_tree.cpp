#include "elimination_tree.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace shellmorph {

TreeSplit unsplit_tree(int supernodes) {
  TreeSplit split;
  split.top.resize(supernodes);
  std::iota(split.top.begin(), split.top.end(), 0);
  return split;
}

TreeSplit split_elimination_tree(const SupernodalLayout& f, const std::vector<double>& own_work) {
  const int n = f.supernodes;
  auto unsplit = [n] { return unsplit_tree(n); };
  // Per supernode: its parent, and its subtree's first supernode, size and work.
  std::vector<int> supernode_of(f.size), parent(n, -1), first(n), count(n, 1);
  std::vector<double> work(own_work.begin(), own_work.begin() + n);
  for (int s = 0; s < n; ++s) {
    for (int k = f.super[s]; k < f.super[s + 1]; ++k) supernode_of[k] = s;
    first[s] = s;
  }
  for (int s = 0; s < n; ++s) {
    const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
    if (height > columns) parent[s] = supernode_of[f.rows[f.pi[s] + columns]];
    const int p = parent[s];
    if (p < 0) continue;
    if (p <= s) return unsplit();  // not in postorder
    work[p] += work[s];
    count[p] += count[s];
    first[p] = std::min(first[p], first[s]);
  }
  for (int s = 0; s < n; ++s)
    if (count[s] != s - first[s] + 1) return unsplit();  // a subtree that is not a range
  std::vector<std::vector<int>> children(n);
  std::vector<int> frontier;
  for (int s = 0; s < n; ++s) {
    if (parent[s] >= 0)
      children[parent[s]].push_back(s);
    else
      frontier.push_back(s);
  }
  std::vector<int> top, best_top;
  std::vector<int> best_frontier = frontier;
  double top_work = 0, best_cost = std::numeric_limits<double>::infinity();
  auto deal = [&](std::vector<int> subtrees, std::vector<int>* group0, std::vector<int>* group1) {
    std::stable_sort(subtrees.begin(), subtrees.end(),
                     [&](int a, int b) { return work[a] > work[b]; });
    double load[2] = {0, 0};
    for (int r : subtrees) {
      const int g = load[1] < load[0] ? 1 : 0;
      load[g] += work[r];
      if (group0) (g == 0 ? group0 : group1)->push_back(r);
    }
    return std::max(load[0], load[1]);
  };
  for (int step = 0; step < 256 && !frontier.empty(); ++step) {
    const double cost = deal(frontier, nullptr, nullptr) + top_work;
    if (cost < best_cost) {
      best_cost = cost;
      best_top = top;
      best_frontier = frontier;
    }
    const auto heaviest = std::max_element(frontier.begin(), frontier.end(),
                                           [&](int a, int b) { return work[a] < work[b]; });
    const int root = *heaviest;
    frontier.erase(heaviest);
    top.push_back(root);
    top_work += work[root];
    for (int c : children[root]) top_work -= work[c];
    frontier.insert(frontier.end(), children[root].begin(), children[root].end());
  }
  std::vector<int> roots[2];
  deal(best_frontier, &roots[0], &roots[1]);
  if (roots[1].empty()) return unsplit();  // one subtree: nothing to share
  TreeSplit split;
  for (int g = 0; g < 2; ++g) {
    std::sort(roots[g].begin(), roots[g].end());
    for (int r : roots[g]) split.groups[g].push_back({first[r], r + 1});
  }
  split.top = best_top;
  std::sort(split.top.begin(), split.top.end());
  split.parallel_work = best_cost;
  split.total_work = 0;
  for (int s = 0; s < n; ++s)
    if (parent[s] < 0) split.total_work += work[s];
  return split;
}

}  // namespace shellmorph
