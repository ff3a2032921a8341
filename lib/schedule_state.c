/* SPDX-License-Identifier: Apache-2.0 */
/* schedule_state.c — the schedule's state as bytes, for checkpoints
 * (pnt_schedule_save / pnt_schedule_load, pnt_schedule.h). Little-endian
 * field by field, so the format does not depend on the struct's layout or
 * the host; a CRC-32 catches damage and every field is checked, since a
 * matching checksum proves nothing about a crafted buffer. */
#include "schedule_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char kMagic[8] = {'P', 'N', 'T', 'S', 'C', 'H', 'E', 'D'};
/* Payload of version 1: the descriptor (4 + 8 + 4 + 8 + 8 + 8), N and the
 * counters (8 + 4 + 8 + 8 + 8 + 8 + 8 + 8), four u8 flags, last clamps and
 * fraction (8 + 8). */
#define PAYLOAD_V1 120u
#define HEADER 16u
#define STATE_SIZE (HEADER + PAYLOAD_V1 + 4u)

typedef struct writer { uint8_t *p; } writer;
static void put_u8(writer *w, uint8_t v) { *w->p++ = v; }
static void put_u32(writer *w, uint32_t v) {
  for (int i = 0; i < 4; ++i) *w->p++ = (uint8_t)(v >> (8 * i));
}
static void put_u64(writer *w, uint64_t v) {
  for (int i = 0; i < 8; ++i) *w->p++ = (uint8_t)(v >> (8 * i));
}
static void put_f64(writer *w, double v) {
  uint64_t bits;
  memcpy(&bits, &v, 8);
  put_u64(w, bits);
}

typedef struct reader { const uint8_t *p; } reader;
static uint8_t get_u8(reader *r) { return *r->p++; }
static uint32_t get_u32(reader *r) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= (uint32_t)*r->p++ << (8 * i);
  return v;
}
static uint64_t get_u64(reader *r) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= (uint64_t)*r->p++ << (8 * i);
  return v;
}
static double get_f64(reader *r) {
  const uint64_t bits = get_u64(r);
  double v;
  memcpy(&v, &bits, 8);
  return v;
}

uint64_t pnt_schedule_state_size(const pnt_schedule *s) { return s ? STATE_SIZE : 0; }

pnt_status pnt_schedule_save(const pnt_schedule *s, void *buffer, uint64_t size,
                             uint64_t *written) {
  if (!s || !buffer) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "schedule save: NULL argument");
  if (size < STATE_SIZE) {
    if (written) *written = STATE_SIZE;
    return pnt_fail(PNT_ERROR_TOO_LARGE, "schedule save: the state needs %u bytes (got %llu)",
                    STATE_SIZE, (unsigned long long)size);
  }
  writer w = {(uint8_t *)buffer};
  memcpy(w.p, kMagic, 8);
  w.p += 8;
  put_u32(&w, PNT_SCHEDULE_STATE_VERSION);
  put_u32(&w, PAYLOAD_V1);
  put_u32(&w, s->desc.discovery_rounds);
  put_f64(&w, s->desc.discovery_budget);
  put_u32(&w, (uint32_t)s->desc.warmup);
  put_f64(&w, s->desc.warmup_max_share);
  put_f64(&w, s->desc.settle_clamp_rate);
  put_f64(&w, s->desc.settle_fraction_change);
  put_u64(&w, s->image_passes);
  put_u32(&w, s->rounds);
  put_f64(&w, s->discovery_evaluations);
  put_f64(&w, s->last_round_evaluations);
  put_u64(&w, s->passes);
  put_u64(&w, s->warmup_passes);
  put_u64(&w, s->entered_passes);
  put_f64(&w, s->entered_samples);
  put_u8(&w, (uint8_t)s->warming);
  put_u8(&w, (uint8_t)s->last_settled);
  put_u8(&w, (uint8_t)s->have_fraction);
  put_u8(&w, (uint8_t)s->warmup_settled);
  put_u64(&w, s->last_clamps);
  put_f64(&w, s->last_fraction);
  put_u32(&w, pnt_crc32(0, buffer, HEADER + PAYLOAD_V1));
  if (written) *written = STATE_SIZE;
  return PNT_OK;
}

static int finite_nonneg(double v) { return v >= 0.0 && v < INFINITY; }
static int unit(double v) { return v >= 0.0 && v <= 1.0; } /* NaN never is */

/* NULL: a state the schedule can reach; else why not. */
static const char *unreachable(const pnt_schedule *s) {
  const pnt_schedule_desc *d = &s->desc;
  if (s->warming > 1 || s->last_settled > 1 || s->have_fraction > 1 || s->warmup_settled > 1)
    return "a flag is not 0 or 1";
  if (s->warming && !d->warmup) return "warming without the warm-up rule";
  if (s->warmup_settled && (s->warming || !d->warmup)) return "warm-up settled and still running";
  if (s->rounds > d->discovery_rounds) return "more discovery rounds than allowed";
  if (!finite_nonneg(s->discovery_evaluations) || !finite_nonneg(s->last_round_evaluations) ||
      s->last_round_evaluations > s->discovery_evaluations ||
      (s->rounds == 0 && s->discovery_evaluations != 0.0))
    return "discovery evaluations inconsistent";
  if (s->warmup_passes > s->passes || s->entered_passes != s->passes - s->warmup_passes)
    return "warm-up and entered passes inconsistent";
  if (s->warmup_passes > (d->warmup ? pnt_schedule_cap_for(s, s->image_passes) : 0))
    return "more warm-up passes than the cap allows";
  if (!finite_nonneg(s->entered_samples) || (s->entered_passes == 0 && s->entered_samples != 0.0))
    return "entered samples inconsistent";
  if (s->have_fraction ? !unit(s->last_fraction) || s->rounds + s->passes == 0
                       : s->last_fraction != 0.0 || s->last_settled || s->last_clamps != 0)
    return "last record inconsistent";
  return NULL;
}

pnt_status pnt_schedule_load(const void *buffer, uint64_t size, pnt_schedule **out) {
  if (!buffer || !out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "schedule load: NULL argument");
  const uint8_t *b = (const uint8_t *)buffer;
  if (size < HEADER || memcmp(b, kMagic, 8) != 0)
    return pnt_fail(PNT_ERROR_CORRUPT_DATA, "schedule load: not a pnt schedule state");
  reader r = {b + 8};
  const uint32_t version = get_u32(&r), payload = get_u32(&r);
  if (version > PNT_SCHEDULE_STATE_VERSION)
    return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION,
                    "schedule load: state format %u is newer than this library's %u", version,
                    PNT_SCHEDULE_STATE_VERSION);
  if (version == 0) return pnt_fail(PNT_ERROR_CORRUPT_DATA, "schedule load: bad format version 0");
  if (payload != PAYLOAD_V1 || size != STATE_SIZE)
    return pnt_fail(PNT_ERROR_CORRUPT_DATA,
                    "schedule load: %llu bytes with a payload of %u (format %u has %u bytes)",
                    (unsigned long long)size, payload, version, STATE_SIZE);
  uint32_t crc;
  {
    reader c = {b + HEADER + PAYLOAD_V1};
    crc = get_u32(&c);
  }
  if (crc != pnt_crc32(0, b, HEADER + PAYLOAD_V1))
    return pnt_fail(PNT_ERROR_CORRUPT_DATA, "schedule load: checksum mismatch (damaged state)");
  pnt_schedule s;
  memset(&s, 0, sizeof s);
  s.desc.discovery_rounds = get_u32(&r);
  s.desc.discovery_budget = get_f64(&r);
  const uint32_t warmup = get_u32(&r);
  s.desc.warmup_max_share = get_f64(&r);
  s.desc.settle_clamp_rate = get_f64(&r);
  s.desc.settle_fraction_change = get_f64(&r);
  s.image_passes = get_u64(&r);
  s.rounds = get_u32(&r);
  s.discovery_evaluations = get_f64(&r);
  s.last_round_evaluations = get_f64(&r);
  s.passes = get_u64(&r);
  s.warmup_passes = get_u64(&r);
  s.entered_passes = get_u64(&r);
  s.entered_samples = get_f64(&r);
  s.warming = get_u8(&r);
  s.last_settled = get_u8(&r);
  s.have_fraction = get_u8(&r);
  s.warmup_settled = get_u8(&r);
  s.last_clamps = get_u64(&r);
  s.last_fraction = get_f64(&r);
  if (warmup > 1) return pnt_fail(PNT_ERROR_CORRUPT_DATA, "schedule load: warmup not 0 or 1");
  s.desc.warmup = (int)warmup;
  if (pnt_schedule_check_desc(&s.desc) != PNT_OK)
    return pnt_fail(PNT_ERROR_CORRUPT_DATA,
                    "schedule load: descriptor out of range (budget, rates, share or warmup)");
  const char *why = unreachable(&s);
  if (why) return pnt_fail(PNT_ERROR_CORRUPT_DATA, "schedule load: %s", why);
  pnt_schedule *copy = (pnt_schedule *)malloc(sizeof *copy);
  if (!copy) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "schedule load: out of memory");
  *copy = s;
  *out = copy;
  return PNT_OK;
}
