/* SPDX-License-Identifier: Apache-2.0 */
// row_pool.h — how pnt-render's worker threads share a pass: rows (or
// blocks of rows) handed out by one atomic counter.
#ifndef PNT_RENDER_ROW_POOL_H
#define PNT_RENDER_ROW_POOL_H

#include <atomic>
#include <vector>

namespace pntr {


// Hands rows out to the calling worker until none is left or the run is
// cancelled; row(y) renders one.
template <class Row>
inline void claim_rows(const std::vector<int> &rows, std::atomic<int> &next_row,
                       const std::atomic<bool> *cancel, std::atomic<bool> &cancelled, Row row) {
  for (int k; (k = next_row.fetch_add(1)) < int(rows.size());) {
    if (cancel && cancel->load(std::memory_order_relaxed)) {
      cancelled = true;
      return;
    }
    row(rows[size_t(k)]);
  }
}

}  // namespace pntr

#endif
