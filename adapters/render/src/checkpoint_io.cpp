// SPDX-License-Identifier: Apache-2.0
// checkpoint_io.cpp — see checkpoint_io.h.
#include "checkpoint_io.h"

#include "scene.h"  // kMaxImageSide
#include "pnt_fail.h"

#include <pnt/pnt_grid.h>
#include <pnt/pnt_io.h>

#include <zlib.h>

#include <cfloat>
#include <cmath>
#include <cstring>

namespace pntr {
namespace {

const char kMagic[8] = {'P', 'N', 'T', 'R', 'C', 'K', 'P', '1'};
constexpr uint32_t kMaxFingerprint = 4096;
// Film bytes per pixel in the file: sum 3 doubles, evals + exceeded u64,
// last evals + exceeded u32, last 3 floats, last_initial 1 float.
constexpr uint64_t kFileBytesPerPixel = 3 * 8 + 2 * 8 + 2 * 4 + 3 * 4 + 4;

struct Writer {
  std::string buf;
  void raw(const void *p, size_t n) { buf.append(static_cast<const char *>(p), n); }
  template <class T> void put(const T &v) { raw(&v, sizeof v); }
  template <class T> void vec(const std::vector<T> &v) { raw(v.data(), v.size() * sizeof(T)); }
};

struct Reader {
  const std::string &buf;
  size_t at = 0, end = 0;  // end: before the crc
  bool ok = true;
  Reader(const std::string &b, size_t e) : buf(b), end(e) {}
  size_t left() const { return end - at; }
  void raw(void *p, size_t n) {
    if (!ok || left() < n) { ok = false; return; }
    if (n) std::memcpy(p, buf.data() + at, n);
    at += n;
  }
  template <class T> void get(T *v) { raw(v, sizeof *v); }
  // n elements; checked against what is left before allocating
  template <class T> void vec(std::vector<T> *v, uint64_t n) {
    if (!ok || n > left() / sizeof(T)) { ok = false; return; }
    v->resize(size_t(n));
    raw(v->data(), size_t(n) * sizeof(T));
  }
};

bool flag(int v) { return v == 0 || v == 1; }
bool finite_nonneg(double v) { return v >= 0 && std::isfinite(v); }
bool unit(double v) { return v >= 0 && v <= 1; }  // NaN never is

constexpr uint64_t kMaxScheduleState = 4096;

// The schedule's state: the core checks it (pnt_schedule_load); here its
// agreement with the counters. "" when it is fine, else why not.
std::string check_schedule(const CheckpointData &c, uint32_t *rounds, uint64_t *passes) {
  pnt_schedule *s = nullptr;
  if (pnt_schedule_load(c.schedule.data(), c.schedule.size(), &s) != PNT_OK)
    return std::string("schedule: ") + pnt_last_error_message();
  *rounds = pnt_schedule_rounds(s);
  *passes = pnt_schedule_passes(s);
  const double evals = pnt_schedule_discovery_evaluations(s);
  pnt_schedule_destroy(s);
  if (evals != double(c.discovery_evals)) return "discovery evaluations inconsistent";
  // progressive renders feed every pass to the schedule, the others none
  if (*passes != 0 && *passes != c.passes) return "schedule passes inconsistent";
  return std::string();
}

}  // namespace

uint32_t checkpoint_crc(const char *p, size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (n > 0) {  // crc32 takes uInt lengths
    const uInt k = uInt(n > (size_t(1) << 30) ? (size_t(1) << 30) : n);
    crc = crc32(crc, reinterpret_cast<const Bytef *>(p), k);
    p += k;
    n -= k;
  }
  return uint32_t(crc);
}

std::string encode_checkpoint(const CheckpointData &c) {
  Writer w;
  w.raw(kMagic, 8);
  w.put(kCheckpointVersion);
  w.put(uint32_t(c.fingerprint.size()));
  w.raw(c.fingerprint.data(), c.fingerprint.size());
  w.put(c.width);
  w.put(c.height);
  w.put(c.passes);
  w.put(c.total_evals);
  w.put(c.total_exceeded);
  w.put(c.total_probes);
  w.put(c.weight_sum);
  w.put(c.image_passes);
  w.put(c.discovery_evals);
  w.put(uint8_t(c.discovered));
  w.put(uint64_t(c.schedule.size()));
  w.raw(c.schedule.data(), c.schedule.size());
  w.put(uint64_t(c.indicator.size()));
  w.vec(c.indicator);
  w.vec(c.sum);
  w.vec(c.evals);
  w.vec(c.exceeded);
  w.vec(c.last_evals);
  w.vec(c.last_exceeded);
  w.vec(c.last);
  w.vec(c.last_initial);
  w.put(uint64_t(c.grid.size()));
  w.raw(c.grid.data(), c.grid.size());
  w.put(uint64_t(c.learning.size()));
  w.raw(c.learning.data(), c.learning.size());
  w.put(checkpoint_crc(w.buf.data(), w.buf.size()));
  return w.buf;
}

namespace {

// The film buffers and the indicator history: every value in its range.
const char *check_buffers(const CheckpointData &c, uint64_t px) {
  for (double v : c.indicator)
    if (!unit(v)) return "indicator out of [0, 1]";
  // sum / weight_sum is the image, a float: each pass adds weight x a float
  for (double v : c.sum)
    if (!(std::fabs(v) <= c.weight_sum * double(FLT_MAX))) return "image sum out of range";
  for (float v : c.last)
    if (!std::isfinite(v)) return "non-finite last pass";
  for (uint64_t i = 0; i < px; ++i) {
    if (!unit(c.last_initial[i])) return "initial-path fraction out of [0, 1]";
    if (c.exceeded[i] > c.evals[i] || c.last_exceeded[i] > c.last_evals[i] ||
        c.last_evals[i] > c.evals[i])
      return "pixel counters inconsistent";
  }
  return nullptr;
}

}  // namespace

pnt_status decode_checkpoint(const std::string &data, const std::string &name,
                             const CheckpointExpect &expect, CheckpointData *out) {
  auto fail = [&](const std::string &why) {
    return pnt_fail(PNT_ERROR_CORRUPT_DATA, "%s: %s", name.c_str(), why.c_str());
  };
  if (data.size() < 16 || std::memcmp(data.data(), kMagic, 8) != 0)
    return fail("not a pnt-render checkpoint");
  uint32_t crc_stored;
  std::memcpy(&crc_stored, data.data() + data.size() - 4, 4);
  if (checkpoint_crc(data.data(), data.size() - 4) != crc_stored)
    return fail("checksum mismatch (damaged checkpoint)");
  Reader r(data, data.size() - 4);
  r.at = 8;
  CheckpointData &c = *out;
  uint32_t version = 0, fplen = 0;
  r.get(&version);
  r.get(&fplen);
  if (r.ok && version == 5)
    return fail("checkpoint version 5 is of an older pnt-render (its schedule is not in the "
                "schedule's own versioned format); this pnt-render reads version " +
                std::to_string(kCheckpointVersion) + ": render anew");
  if (!r.ok || version != kCheckpointVersion)
    return fail("unsupported checkpoint version (this pnt-render reads version " +
                std::to_string(kCheckpointVersion) + ")");
  if (fplen > kMaxFingerprint) return fail("fingerprint too long");
  c.fingerprint.assign(fplen, '\0');
  r.raw(&c.fingerprint[0], fplen);
  r.get(&c.width);
  r.get(&c.height);
  if (!r.ok) return fail("truncated checkpoint");
  if (c.width < 1 || c.height < 1 || c.width > uint32_t(kMaxImageSide) ||
      c.height > uint32_t(kMaxImageSide))
    return fail("image size out of range");
  if ((expect.width && c.width != expect.width) || (expect.height && c.height != expect.height))
    return fail("checkpoint is of another image size");
  uint8_t discovered = 0;
  r.get(&c.passes);
  r.get(&c.total_evals);
  r.get(&c.total_exceeded);
  r.get(&c.total_probes);
  r.get(&c.weight_sum);
  r.get(&c.image_passes);
  r.get(&c.discovery_evals);
  r.get(&discovered);
  uint64_t ssize = 0;
  r.get(&ssize);
  if (!r.ok || ssize > kMaxScheduleState || ssize > r.left()) return fail("truncated checkpoint");
  c.schedule.assign(data, r.at, size_t(ssize));
  r.at += size_t(ssize);
  uint64_t nind = 0;
  r.get(&nind);
  if (!r.ok) return fail("truncated checkpoint");
  if (!flag(discovered)) return fail("flag not 0 or 1");
  c.discovered = discovered != 0;
  if (c.image_passes > c.passes || c.total_exceeded > c.total_evals ||
      c.total_probes > c.total_evals || c.discovery_evals > c.total_probes)
    return fail("counters inconsistent (image passes <= passes, exceeded and probes <= "
                "evaluations)");
  if (!c.discovered && c.passes > 0) return fail("passes before discovery");
  // every pass in the image weighs its samples, the others 0
  if (!finite_nonneg(c.weight_sum) || (c.weight_sum == 0) != (c.image_passes == 0) ||
      (expect.spp > 0 && c.weight_sum != double(c.image_passes) * double(expect.spp)))
    return fail("image weight inconsistent with its passes");
  uint32_t rounds = 0;
  uint64_t spasses = 0;
  const std::string schedule_problem = check_schedule(c, &rounds, &spasses);
  if (!schedule_problem.empty()) return fail(schedule_problem);
  // one indicator per discovery round and per progressive pass
  if (nind != uint64_t(rounds) + spasses)
    return fail("indicator history inconsistent");
  const uint64_t px = uint64_t(c.width) * c.height;
  if (nind > r.left() / 8 || px > (r.left() - nind * 8) / kFileBytesPerPixel)
    return fail("truncated checkpoint");
  r.vec(&c.indicator, nind);
  r.vec(&c.sum, 3 * px);
  r.vec(&c.evals, px);
  r.vec(&c.exceeded, px);
  r.vec(&c.last_evals, px);
  r.vec(&c.last_exceeded, px);
  r.vec(&c.last, 3 * px);
  r.vec(&c.last_initial, px);
  uint64_t gsize = 0, lsize = 0;
  r.get(&gsize);
  if (!r.ok || gsize > r.left()) return fail("truncated checkpoint");
  const size_t grid_at = r.at;
  r.at += size_t(gsize);
  r.get(&lsize);  // the learning state: whatever is left
  if (!r.ok || lsize != r.left()) return fail("truncated checkpoint");
  c.learning.assign(data, r.at, size_t(lsize));
  if (const char *why = check_buffers(c, px)) return fail(why);
  c.grid.assign(data, grid_at, size_t(gsize));
  pnt_grid *g = nullptr;
  if (pnt_grid_deserialize(c.grid.data(), gsize, &g) != PNT_OK)
    return fail(std::string("grid: ") + pnt_last_error_message());
  const uint64_t cells = pnt_grid_cell_count(g);
  pnt_grid_destroy(g);
  if (expect.grid_cells && cells != expect.grid_cells) return fail("grid does not match this run");
  return PNT_OK;
}

}  // namespace pntr
