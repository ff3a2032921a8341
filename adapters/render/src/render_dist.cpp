// SPDX-License-Identifier: Apache-2.0
// render_dist.cpp — the rule that deals rows to ranks, and the renderer's
// side of several processes: its rows, and the film gathered on rank 0.
// No MPI here (render_mpi.cpp has it).
#include "render_dist.h"
#include "render.h"
#include "pnt_fail.h"

#include <cstring>

namespace pntr {

std::vector<int> rows_of_rank(int height, int block, int rank, int size) {
  std::vector<int> rows;
  if (block < 1) block = 1;
  for (int y0 = 0, b = 0; y0 < height; y0 += block, ++b)
    if (size <= 1 || b % size == rank)
      for (int y = y0; y < height && y < y0 + block; ++y) rows.push_back(y);
  return rows;
}

void Renderer::set_exchange(PassExchange *ex) {
  exchange_ = ex;
  rows_ = ex ? rows_of_rank(height_, row_block(), ex->rank(), ex->size())
             : rows_of_rank(height_, row_block(), 0, 1);
}

namespace {

// Appends (pack) or reads back (unpack) `per_pixel` values of v for every
// pixel of `rows`, row by row.
template <class T>
void pack_rows(std::vector<char> *out, const std::vector<T> &v, const std::vector<int> &rows,
               size_t width, size_t per_pixel) {
  const size_t n = width * per_pixel * sizeof(T);
  for (int y : rows) {
    const char *p = reinterpret_cast<const char *>(v.data() + size_t(y) * width * per_pixel);
    out->insert(out->end(), p, p + n);
  }
}

template <class T>
bool unpack_rows(const std::vector<char> &in, size_t *at, std::vector<T> *v,
                 const std::vector<int> &rows, size_t width, size_t per_pixel) {
  const size_t n = width * per_pixel * sizeof(T);
  for (int y : rows) {
    if (in.size() - *at < n) return false;
    std::memcpy(v->data() + size_t(y) * width * per_pixel, in.data() + *at, n);
    *at += n;
  }
  return true;
}

}  // namespace

pnt_status Renderer::gather_film() {
  if (!exchange_ || exchange_->size() <= 1) return PNT_OK;
  const size_t w = size_t(width_);
  std::vector<char> mine;
  pack_rows(&mine, sum_, rows_, w, 3);
  pack_rows(&mine, last_, rows_, w, 3);
  pack_rows(&mine, evals_, rows_, w, 1);
  pack_rows(&mine, exceeded_, rows_, w, 1);
  pack_rows(&mine, last_evals_, rows_, w, 1);
  pack_rows(&mine, last_exceeded_, rows_, w, 1);
  pack_rows(&mine, last_initial_, rows_, w, 1);
  std::vector<std::vector<char>> all;
  const pnt_status st = exchange_->gather(mine, &all);
  if (st != PNT_OK) return st;
  if (exchange_->rank() != 0) return PNT_OK;
  for (int r = 1; r < exchange_->size(); ++r) {
    const std::vector<int> rows = rows_of_rank(height_, row_block(), r, exchange_->size());
    const std::vector<char> &in = all[size_t(r)];
    size_t at = 0;
    const bool ok = unpack_rows(in, &at, &sum_, rows, w, 3) && unpack_rows(in, &at, &last_, rows, w, 3) &&
                    unpack_rows(in, &at, &evals_, rows, w, 1) &&
                    unpack_rows(in, &at, &exceeded_, rows, w, 1) &&
                    unpack_rows(in, &at, &last_evals_, rows, w, 1) &&
                    unpack_rows(in, &at, &last_exceeded_, rows, w, 1) &&
                    unpack_rows(in, &at, &last_initial_, rows, w, 1);
    if (!ok || at != in.size())
      return pnt_fail(PNT_ERROR_CORRUPT_DATA, "rank %d sent a film share of the wrong size", r);
  }
  return PNT_OK;
}

}  // namespace pntr
