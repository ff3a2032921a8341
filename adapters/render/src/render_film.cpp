// SPDX-License-Identifier: Apache-2.0
// render_film.cpp — pnt-render's film: the per-pixel sums of the passes, the last pass and the AOVs
// (see render.h). The pass driver (render_passes.cpp) fills them.
#include "render.h"

#include "pnt_fail.h"

#include <cinttypes>
#include <new>

namespace pntr {

// The film's buffers, checked against the memory cap before allocating.
pnt_status Renderer::setup_film() {
  const size_t px = size_t(width_) * size_t(height_);
  const uint64_t film_bytes = uint64_t(px) * kFilmBytesPerPixel;
  if (film_bytes > settings_.max_film_bytes) {
    return pnt_fail(PNT_ERROR_TOO_LARGE,
                    "film %dx%d needs %" PRIu64 " MiB of buffers, above the cap of %" PRIu64
                    " MiB (--max-film-memory)",
                    width_, height_, film_bytes >> 20, uint64_t(settings_.max_film_bytes >> 20));
  }
  try {
    last_initial_.assign(px, 0.0f);
    sum_.assign(3 * px, 0.0);
    last_.assign(3 * px, 0.0f);
    evals_.assign(px, 0);
    exceeded_.assign(px, 0);
    last_evals_.assign(px, 0);
    last_exceeded_.assign(px, 0);
    pass_rgb_.assign(3 * px, 0.0f);  // sized here, so a pass never allocates them
    pass_evals_.assign(px, 0);
    pass_exceeded_.assign(px, 0);
    pass_initial_.assign(px, 0.0f);
  } catch (const std::bad_alloc &) {
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "film %dx%d: out of memory for its buffers (%" PRIu64
                    " MiB)", width_, height_, film_bytes >> 20);
  }
  passes_ = total_evals_ = total_exceeded_ = 0;
  return PNT_OK;
}

void Renderer::image(std::vector<float> *rgb) const {
  rgb->resize(sum_.size());
  if (weight_sum_ <= 0) {  // only warm-up passes so far (or none): the last one
    for (size_t i = 0; i < sum_.size(); ++i) (*rgb)[i] = last_[i];
    return;
  }
  const double inv = 1.0 / weight_sum_;
  for (size_t i = 0; i < sum_.size(); ++i) (*rgb)[i] = float(sum_[i] * inv);
}

void Renderer::aov_initial_path_last(std::vector<float> *out) const { *out = last_initial_; }

void Renderer::aov_evaluations(std::vector<float> *out) const {
  out->resize(evals_.size());
  for (size_t i = 0; i < evals_.size(); ++i)
    (*out)[i] = passes_ ? float(double(evals_[i]) / double(passes_)) : 0.0f;
}

void Renderer::aov_clamp_rate_last(std::vector<float> *out) const {
  out->resize(last_evals_.size());
  for (size_t i = 0; i < last_evals_.size(); ++i)
    (*out)[i] = last_evals_[i] ? float(last_exceeded_[i]) / float(last_evals_[i]) : 0.0f;
}

void Renderer::aov_clamp_rate_all(std::vector<float> *out) const {
  out->resize(evals_.size());
  for (size_t i = 0; i < evals_.size(); ++i)
    (*out)[i] = evals_[i] ? float(double(exceeded_[i]) / double(evals_[i])) : 0.0f;
}

}  // namespace pntr
