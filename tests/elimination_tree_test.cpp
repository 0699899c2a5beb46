// split_elimination_tree: two groups of whole subtrees and the supernodes
// above them, on hand-made layouts whose trees are known.
#include "elimination_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace shellmorph {
namespace {

//! A layout of one-column supernodes whose elimination tree is `parent`
//! (-1 for a root): supernode s holds column s, and its rows are s and then
//! its ancestors, ascending, as a factor's would be.
struct TreeLayout {
  std::vector<int> perm, super, pi, px, rows;
  SupernodalLayout layout;
  explicit TreeLayout(const std::vector<int>& parent) {
    const int n = static_cast<int>(parent.size());
    pi.push_back(0);
    px.push_back(0);
    for (int s = 0; s < n; ++s) {
      perm.push_back(s);
      super.push_back(s);
      rows.push_back(s);
      for (int a = parent[s]; a >= 0; a = parent[a]) rows.push_back(a);
      std::sort(rows.begin() + pi.back() + 1, rows.end());
      px.push_back(px.back() + static_cast<int>(rows.size()) - pi.back());
      pi.push_back(static_cast<int>(rows.size()));
    }
    super.push_back(n);
    layout = {n, n, perm.data(), super.data(), pi.data(), px.data(), rows.data()};
  }
};

std::vector<int> supernodes_of(const std::vector<std::pair<int, int>>& ranges) {
  std::vector<int> all;
  for (const auto& [begin, end] : ranges)
    for (int s = begin; s < end; ++s) all.push_back(s);
  return all;
}

TEST(EliminationTree, SplitsTwoEqualSubtreesUnderTheirRoot) {
  //        6
  //    2       5
  //   0 1     3 4
  const TreeLayout t({2, 2, 6, 5, 5, 6, -1});
  const TreeSplit split = split_elimination_tree(t.layout, std::vector<double>(7, 1.0));
  ASSERT_TRUE(split.splits());
  std::vector<int> groups[2] = {supernodes_of(split.groups[0]), supernodes_of(split.groups[1])};
  std::sort(groups, groups + 2);
  EXPECT_EQ(groups[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(groups[1], (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(split.top, std::vector<int>{6});
  EXPECT_EQ(split.total_work, 7);
  EXPECT_EQ(split.parallel_work, 4) << "one group and the root";
  EXPECT_EQ(split.saved_work(), 3);
}

TEST(EliminationTree, MovesRootsIntoTheTopWhileThatPays) {
  //          6
  //          5
  //      2       4
  //     0 1      3
  // Under 5 the subtrees of 2 (3 supernodes) and 4 (2) are dealt apart, with
  // 5 and 6 in the top: max(3, 2) + 2 = 5 against 7 on one thread. Moving 2
  // into the top as well would not lower it.
  const std::vector<int> parent = {2, 2, 5, 4, 5, 6, -1};
  const TreeLayout t(parent);
  const TreeSplit split = split_elimination_tree(t.layout, std::vector<double>(7, 1.0));
  ASSERT_TRUE(split.splits());
  EXPECT_EQ(split.top, (std::vector<int>{5, 6}));
  EXPECT_EQ(supernodes_of(split.groups[0]), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(supernodes_of(split.groups[1]), (std::vector<int>{3, 4}));
  EXPECT_EQ(split.parallel_work, 5);
  // A group's subtrees reach the top only through their roots, and the top
  // holds its own supernodes' ancestors.
  for (int g = 0; g < 2; ++g)
    for (const auto& [begin, end] : split.groups[g])
      for (int s = begin; s + 1 < end; ++s) EXPECT_LT(parent[s], end) << s;
  for (int s : split.top)
    if (parent[s] >= 0)
      EXPECT_NE(std::find(split.top.begin(), split.top.end(), parent[s]), split.top.end()) << s;
}

TEST(EliminationTree, WeighsBySupernodeWork) {
  // The first test's tree with 3 and 4 ten times heavier: 5 goes to the
  // top too, and its children are dealt apart, 2's subtree joining the
  // lighter (the first, on a tie): max(10 + 3, 10) + 2 = 15 against 25.
  const TreeLayout t({2, 2, 6, 5, 5, 6, -1});
  const TreeSplit split = split_elimination_tree(t.layout, {1, 1, 1, 10, 10, 1, 1});
  ASSERT_TRUE(split.splits());
  EXPECT_EQ(split.top, (std::vector<int>{5, 6}));
  EXPECT_EQ(supernodes_of(split.groups[0]), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(supernodes_of(split.groups[1]), (std::vector<int>{4}));
  EXPECT_EQ(split.parallel_work, 15);
  EXPECT_EQ(split.total_work, 25);
}

TEST(EliminationTree, DoesNotSplitAChainOrAForeignNumbering) {
  const TreeLayout chain({1, 2, 3, -1});
  TreeSplit split = split_elimination_tree(chain.layout, std::vector<double>(4, 1.0));
  EXPECT_FALSE(split.splits());
  EXPECT_EQ(split.top, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(split.saved_work(), 0);
  // A parent numbered before its child: not CHOLMOD's postorder.
  TreeLayout reversed({-1, 0, 0});
  split = split_elimination_tree(reversed.layout, std::vector<double>(3, 1.0));
  EXPECT_FALSE(split.splits());
  EXPECT_EQ(split.top, (std::vector<int>{0, 1, 2}));
}

}  // namespace
}  // namespace shellmorph
