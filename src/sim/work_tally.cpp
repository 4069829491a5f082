#include "armrehab/sim/work_tally.hpp"

#include <array>
#include <atomic>

namespace armrehab::sim {
namespace {

// Process totals: written once per tally's lifetime (a trial), so contention is nil.
std::atomic<long> g_steps{0}, g_calls{0}, g_samples{0}, g_step_samples{0};
std::array<std::atomic<long>, kSceneSlots> g_by_scene{};
constexpr std::array<const char*, kSceneSlots> kSlotNames = {
    "scene_able_arm.xml", "scene_emu_arm.xml", "scene_arm.xml", "scene_able.xml", "scene_emu.xml", "other"};
std::atomic<std::int64_t> g_driver_ns{0}, g_mujoco_ns{0}, g_models_ns{0}, g_setup_ns{0};

}  // namespace

int scene_slot(const std::string& scene_file) {
  for (int i = 0; i + 1 < kSceneSlots; ++i) {
    if (scene_file == kSlotNames[i]) return i;
  }
  return kSceneSlots - 1;
}

const char* scene_slot_name(int slot) {
  return slot >= 0 && slot < kSceneSlots ? kSlotNames[slot] : "other";
}

WorkTally::~WorkTally() {
  g_steps.fetch_add(steps_, std::memory_order_relaxed);
  g_by_scene[slot_].fetch_add(steps_, std::memory_order_relaxed);
  g_calls.fetch_add(driver_calls_, std::memory_order_relaxed);
  g_samples.fetch_add(driver_samples_, std::memory_order_relaxed);
  g_driver_ns.fetch_add(driver_ns_, std::memory_order_relaxed);
  g_step_samples.fetch_add(step_samples_, std::memory_order_relaxed);
  g_mujoco_ns.fetch_add(mujoco_ns_, std::memory_order_relaxed);
  g_models_ns.fetch_add(models_ns_, std::memory_order_relaxed);
}

WorkTotals work_totals() {
  WorkTotals t;
  t.plant_steps = g_steps.load();
  for (int i = 0; i < kSceneSlots; ++i) t.steps_by_scene[i] = g_by_scene[i].load();
  t.driver_calls = g_calls.load();
  t.driver_samples = g_samples.load();
  t.driver_sampled_s = 1e-9 * static_cast<double>(g_driver_ns.load());
  t.step_samples = g_step_samples.load();
  t.mujoco_sampled_s = 1e-9 * static_cast<double>(g_mujoco_ns.load());
  t.models_sampled_s = 1e-9 * static_cast<double>(g_models_ns.load());
  t.subject_setup_s = 1e-9 * static_cast<double>(g_setup_ns.load());
  return t;
}

void reset_work_totals() {
  g_steps.store(0);
  for (auto& s : g_by_scene) s.store(0);
  g_calls.store(0);
  g_samples.store(0);
  g_driver_ns.store(0);
  g_step_samples.store(0);
  g_mujoco_ns.store(0);
  g_models_ns.store(0);
  g_setup_ns.store(0);
}

void add_subject_setup(std::int64_t ns) { g_setup_ns.fetch_add(ns, std::memory_order_relaxed); }

}  // namespace armrehab::sim
