// Two groups of whole subtrees of a supernodal factor's elimination tree,
// which two threads can work through side by side, and the supernodes above
// them (the top), which depend on both. The rounded triangular solves and
// the numeric factorization split their supernodes this way, each weighing
// a supernode by its own work.
#pragma once

#include "supernodal_layout.h"

#include <utility>
#include <vector>

namespace shellmorph {

struct TreeSplit {
  //! Per group, its subtrees as ranges of supernodes [first, root + 1),
  //! ascending; empty when the tree does not split.
  std::vector<std::pair<int, int>> groups[2];
  //! The other supernodes, ascending: every one of them when the tree does
  //! not split. Their ancestors are top supernodes too.
  std::vector<int> top;
  //! The estimated work on two threads, the larger group's plus the top's,
  //! and on one, the sum of all; both 1 when the tree does not split.
  double parallel_work = 1, total_work = 1;

  bool splits() const { return !groups[1].empty(); }
  //! What a second thread saves, in the units of the weights.
  double saved_work() const { return total_work - parallel_work; }
};

//! Every supernode in the top.
TreeSplit unsplit_tree(int supernodes);

//! A supernode's parent holds the first row below its own columns. CHOLMOD
//! numbers the supernodes in postorder, so a subtree is a range ending at
//! its root; in any other numbering the tree is not split. The groups are
//! found by moving the root of the heaviest subtree into the top while that
//! lowers the estimated work on two threads, max(group 0, group 1) + top,
//! the subtrees being dealt to the lighter group, heaviest first.
//! `own_work`: per supernode, the work of that supernode alone.
TreeSplit split_elimination_tree(const SupernodalLayout& layout,
                                 const std::vector<double>& own_work);

}  // namespace shellmorph
