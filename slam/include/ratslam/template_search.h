// Exact accelerated template matching for large template sets.
//
// ViewTemplates::Match computes D_j (the smallest SAD over the 81 shifts) for every template j,
// cut short by the bound the best D/T so far sets. TemplateSearch gives the same TemplateMatch and
// the same D/T, bit for bit, but first bounds every template from below with a coarse level: the
// sub frame split into 2 x 2 cells, SAD >= sum over cells of |cell sum of the frame's shifted window
// - cell sum of the template| (triangle inequality per cell), minimised over the shifts. Four
// numbers per template and 81 x 4 per frame make this bound about 20 times cheaper than the SAD.
// Templates it does not cut get the same bound from 4 x 4 cells, tighter and 4 times dearer.
// The template with the smallest bound is matched first (it is usually the match, which makes the
// bound tight), then every template whose bound is below what it would need to beat the best
// ratio so far gets the exact SAD; the others cannot win. Ties go to the smaller template id, as
// in the in-order search. Without AVX2 every bound is 0 and the search is the plain one. Below
// kMinIndexedTemplates templates the frame's cell sums cost more than they save, so Match is the
// in-order search itself. The exact SADs read the templates from the ViewTemplates store; the
// index keeps only the cell sums (40 bytes a template).
#pragma once

#include <cstdint>
#include <vector>

#include "ratslam/params.h"
#include "ratslam/view_templates.h"

namespace ratslam {

class TemplateSearch {
 public:
  static constexpr int kMinIndexedTemplates = 256;

  explicit TemplateSearch(const ViewTemplateParams& params);

  // Indexes the templates of vt added since the last call (vt must only grow between calls, as
  // ViewTemplates does; after a Load, use a fresh TemplateSearch).
  void Sync(const ViewTemplates& vt);
  int size() const { return size_; }
  // Heap bytes of the index.
  size_t MemoryBytes() const;

  // ViewTemplates::Match(frame, best_ratio), with vt's templates and thresholds. vt must be the
  // store last synced, with nothing added since (std::logic_error otherwise).
  TemplateMatch Match(const ViewTemplates& vt, const PreparedFrame& frame,
                      double* best_ratio = nullptr) const;
  // Templates whose exact SAD the last Match computed (the rest were cut by their bound).
  int last_exact() const { return last_exact_; }

 private:
  ViewTemplateParams params_;
  int block_bytes_ = 0;
  int shifts_ = 0;
  int size_ = 0;
  std::vector<int> shift_order_;      // as ViewTemplates: zero shift first
  std::vector<uint16_t> cells_;       // each template's 2 x 2 cell sums
  std::vector<uint16_t> fine_cells_;  // each template's 4 x 4 cell sums
  mutable int last_exact_ = 0;
};

}  // namespace ratslam
