// SPDX-License-Identifier: Apache-2.0
// driver_replay.cpp — the C++ driver's pass plan (pnt/cpp/pass_plan.hpp) on
// recorded pass statistics, as an extern "C" entry for ctypes: the Python
// test python/tests/test_driver_replay.py feeds the same statistics to the
// Mitsuba helper's loop (python/pnt/driver.py) and compares the decisions.
// A test library only (libpnt_driver_replay.so), never installed.
#include <pnt/cpp/pass_plan.hpp>

#include <cstddef>
#include <cstdint>

extern "C" {

// Runs n steps of the plan's loop (Begin, Weight, DiscoveryPoints, End)
// with step i's statistics and samples; writes each step's kind ('D', 'W',
// 'I'), weight and probe points, and the learning passes begun. Returns
// PassPlan::Start's status (the steps still run: a failed start is off).
__attribute__((visibility("default"))) int pnt_test_plan_replay(
    const pnt_schedule_desc *desc, uint64_t image_passes, uint32_t fixed_points, int on,
    const pnt_pass_stats *stats, const double *samples, size_t n, char *kinds,
    double *weights, uint32_t *points, uint64_t *learning_passes) {
  if (desc == nullptr || (n > 0 && (stats == nullptr || samples == nullptr || kinds == nullptr ||
                                    weights == nullptr || points == nullptr)))
    return PNT_ERROR_INVALID_ARGUMENT;
  pnt::PassPlanSettings settings;
  settings.on = on != 0;
  settings.schedule = *desc;
  settings.image_passes = image_passes;
  settings.fixed_points = fixed_points;
  pnt::PassPlan plan;
  const pnt_status status = plan.Start(settings);
  for (size_t i = 0; i < n; ++i) {
    kinds[i] = char(plan.Begin());
    weights[i] = plan.Weight(samples[i]);
    points[i] = plan.DiscoveryPoints();
    plan.End(stats[i], samples[i]);
  }
  if (learning_passes != nullptr) *learning_passes = plan.learning_passes();
  return status;
}

}  // extern "C"
