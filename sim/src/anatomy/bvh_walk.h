// The one depth-first walk under every BVH query of the lumens (tree_lumen.cpp: partners,
// hulls, nearest, collect, nearest-of-a-segment, fillets; mesh_lumen.cpp: nearest, within).
// A query says what to do with one popped node; the walk keeps the stack:
//
//   WalkBvh(root_bound, [&](const BvhEntry& e, BvhStack& s) {
//     if (e.bound > best) return;                         // prune
//     if (leaf) { ...primitives...; return; }
//     s.Push(far_child, far_bound); s.Push(near_child, near_bound);  // the last pushed is next
//   });
//
// The stack is fixed, so a query allocates nothing: a BVH over n primitives, a few per leaf, is
// about log2(n) deep (20 at 1e6) and a walk holds at most one entry per level plus one, so
// kCapacity is never reached; a push beyond it would be dropped rather than overflow.
#pragma once

#include "sim/types.h"

namespace sim {

struct BvhEntry {
  int node = 0;
  Real bound = 0;  ///< what the query computed for the node when it pushed it (a distance bound)
};

class BvhStack {
 public:
  static constexpr int kCapacity = 128;
  void Push(int node, Real bound = 0) {
    if (top_ < kCapacity) entries_[top_++] = {node, bound};
  }
  bool Pop(BvhEntry& e) {
    if (top_ == 0) return false;
    e = entries_[--top_];
    return true;
  }
  /// ends the walk (a query that has its answer)
  void Clear() { top_ = 0; }

 private:
  BvhEntry entries_[kCapacity];
  int top_ = 0;
};

/// Walks from the root (node 0, pushed with `root_bound`) until the stack is empty:
/// visit(const BvhEntry&, BvhStack&) per popped node.
template <class Visit>
void WalkBvh(Real root_bound, Visit&& visit) {
  BvhStack stack;
  stack.Push(0, root_bound);
  for (BvhEntry e; stack.Pop(e);) visit(e, stack);
}

}  // namespace sim
