#pragma once
// Cheap counters of where a run's time goes, for `armrehab bench floor` (docs/cluster.md): plant
// steps; at one step in kSampleEvery, the time of the plant's MuJoCo step (mj_step1 + mj_step2)
// and of its own models around it (cuffs, girdle, sensors); and the time of the virtual subject's
// torque() at one call in kSampleEvery.
// A WorkTally's counters are plain members, bumped in the real-time path (no atomic, no lock, no
// allocation; a timed call reads CLOCK_MONOTONIC twice and a timed step five times, a vDSO call
// each); its destructor adds them once to the process totals, which work_totals() reads. Owners:
// each Plant (its steps), and SimHardware and the free-arm session (the subject's calls).

#include <array>
#include <cstdint>
#include <ctime>
#include <string>

namespace armrehab::sim {

// Plant steps are also counted by scene file, in these slots (the last one: any other file).
inline constexpr int kSceneSlots = 6;
int scene_slot(const std::string& scene_file);
const char* scene_slot_name(int slot);  // "scene_able_arm.xml", ..., "other"

struct WorkTotals {
  long plant_steps = 0;        // Plant::step() calls
  std::array<long, kSceneSlots> steps_by_scene{};  // the same, by scene_slot()
  long driver_calls = 0;       // ArmDriver::torque() calls
  long driver_samples = 0;     // of which timed
  double driver_sampled_s = 0; // time of the timed calls [s]
  long step_samples = 0;       // plant steps timed
  double mujoco_sampled_s = 0; // their mj_step1 + mj_step2 [s]
  double models_sampled_s = 0; // their cuffs, girdle, inputs and sensors [s]
  double subject_setup_s = 0;  // building the subjects (a reaching subject's plan) [s]
  // Estimated totals [s]: a sampled mean times the count.
  double driver_s() const {
    return driver_samples > 0 ? driver_sampled_s * static_cast<double>(driver_calls) / driver_samples : 0.0;
  }
  double mujoco_s() const {
    return step_samples > 0 ? mujoco_sampled_s * static_cast<double>(plant_steps) / step_samples : 0.0;
  }
  double plant_models_s() const {
    return step_samples > 0 ? models_sampled_s * static_cast<double>(plant_steps) / step_samples : 0.0;
  }
};

// Totals of every WorkTally destroyed since the last reset (thread-safe).
WorkTotals work_totals();
void reset_work_totals();
// Adds a subject's construction time to the totals (set-up, not the real-time path).
void add_subject_setup(std::int64_t ns);

class WorkTally {
 public:
  // Coprime with 10, so that the samples fall on every phase of the 1 kHz outer tick over 10 kHz
  // steps.
  static constexpr long kSampleEvery = 63;

  WorkTally() = default;
  WorkTally(const WorkTally&) = delete;
  WorkTally& operator=(const WorkTally&) = delete;
  ~WorkTally();

  // Counts a plant step; true when this step is to be timed (one in kSampleEvery).
  bool count_step() { return ++steps_ % kSampleEvery == 0; }
  // A timed step: its MuJoCo part and its models' part [ns].
  void add_step_sample(std::int64_t mujoco_ns, std::int64_t models_ns) {
    mujoco_ns_ += mujoco_ns;
    models_ns_ += models_ns;
    ++step_samples_;
  }
  void set_scene_slot(int slot) { slot_ = slot; }
  // Calls f() and returns its result, timing one call in kSampleEvery.
  template <class F>
  auto timed_driver(F&& f) {
    if (++driver_calls_ % kSampleEvery != 0) return f();
    const std::int64_t t0 = now_ns();
    auto r = f();
    driver_ns_ += now_ns() - t0;
    ++driver_samples_;
    return r;
  }
  long steps() const { return steps_; }

  // CLOCK_MONOTONIC [ns].
  static std::int64_t now_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  }

 private:
  long steps_ = 0;
  int slot_ = kSceneSlots - 1;
  long driver_calls_ = 0;
  long driver_samples_ = 0;
  std::int64_t driver_ns_ = 0;
  long step_samples_ = 0;
  std::int64_t mujoco_ns_ = 0, models_ns_ = 0;
};

}  // namespace armrehab::sim
