// Cost of the executive's ticks and its overhead over the plant in lockstep.
//
//   BM_InnerTickAble      Executive::tick of the ABLE (1 kHz, an outer tick on every tick),
//                         enabled, transparent controller, over an idle HardwareInterface that
//                         returns a fixed sample and whose write() only stores the torque: the
//                         controller side alone (read, model-based compensation, limiter,
//                         supervisor, outer tick). Counter inner_stage_p50_ns: the executive's own
//                         timing of the inner stage (read to write), from its lateness histogram.
//   BM_InnerTickEmu       EMU (10 kHz) ticks that carry no outer tick, same stub (manual timing).
//   BM_OuterTickEmu       EMU ticks that carry the outer tick (inner + outer), same stub.
//   BM_PlantOnly          SimHardware::write alone on the ABLE + arm scene with the posture
//                         subject: the plant steps of one 1 kHz inner tick (10 of 0.1 ms).
//   BM_ExecutiveLockstep  Executive::tick of an ABLE + arm Session (SimHardware, subject).
//   BM_ExecutiveOverhead  the two above in alternating blocks in one function; counter ratio =
//                         executive time / plant time for the same plant steps, and
//                         ratio_block_median the median of that ratio over the block pairs.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "armrehab/human/posture_subject.hpp"
#include "armrehab/protocol/session.hpp"
#include "armrehab/protocol/tick_bench.hpp"

namespace {

using armrehab::VecN;
using armrehab::model::RobotKind;
using Clock = std::chrono::steady_clock;
namespace rt = armrehab::rt;
namespace protocol = armrehab::protocol;
using protocol::PlantOnly;
using protocol::IdleDriveStack;



void set_common_counters(benchmark::State& state, const IdleDriveStack& s) {
  state.counters["inner_stage_p50_ns"] = static_cast<double>(s.executive->lateness().percentile(50));
  state.counters["inner_stage_p99_ns"] = static_cast<double>(s.executive->lateness().percentile(99));
  state.counters["enabled"] = s.supervisor.state() == armrehab::safety::SafetyState::kEnabled;
}

void BM_InnerTickAble(benchmark::State& state) {
  IdleDriveStack s(RobotKind::kAble);
  for (auto _ : state) s.executive->tick();
  set_common_counters(state, s);
}
BENCHMARK(BM_InnerTickAble);

// One timed tick per iteration, chosen by whether it carries the outer tick; the others run
// untimed in between.
void emu_tick(benchmark::State& state, bool outer) {
  IdleDriveStack s(RobotKind::kEmu);
  rt::Executive& ex = *s.executive;
  for (auto _ : state) {
    while ((ex.ticks() % s.every == 0) != outer) ex.tick();
    const auto t0 = Clock::now();
    ex.tick();
    const auto t1 = Clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
  set_common_counters(state, s);
}
void BM_InnerTickEmu(benchmark::State& state) { emu_tick(state, false); }
void BM_OuterTickEmu(benchmark::State& state) { emu_tick(state, true); }
BENCHMARK(BM_InnerTickEmu)->UseManualTime();
BENCHMARK(BM_OuterTickEmu)->UseManualTime();


constexpr int kBlock = 500;  // ticks per block; the plant-only scene is reset between blocks

void BM_PlantOnly(benchmark::State& state) {
  PlantOnly p;
  int i = 0;
  for (auto _ : state) {
    if (i++ % kBlock == 0) {
      state.PauseTiming();
      p.reset();
      state.ResumeTiming();
    }
    p.hardware.write(p.tau);
  }
  state.counters["plant_steps_per_tick"] = p.hardware.substeps();
}
BENCHMARK(BM_PlantOnly);

// An enabled ABLE + arm Session.
std::unique_ptr<protocol::Session> lockstep_session() {
  auto s = std::make_unique<protocol::Session>(protocol::bench_session_config(RobotKind::kAble));
  s->executive().start();
  s->executive().post({rt::HostCommandType::kEnable});
  for (int k = 0; k < 10; ++k) s->executive().tick();
  return s;
}

void BM_ExecutiveLockstep(benchmark::State& state) {
  auto s = lockstep_session();
  for (auto _ : state) s->executive().tick();
  state.counters["enabled"] = s->supervisor().state() == armrehab::safety::SafetyState::kEnabled;
}
BENCHMARK(BM_ExecutiveLockstep);

// Alternating blocks: kBlock executive ticks, then kBlock plant-only writes (same plant steps).
void BM_ExecutiveOverhead(benchmark::State& state) {
  auto s = lockstep_session();
  PlantOnly p;
  double exec_s = 0, plant_s = 0;
  long ticks = 0;
  std::vector<double> block_ratios;  // executive / plant time of each block pair
  block_ratios.reserve(1 << 12);
  bool executive_first = true;
  for (auto _ : state) {
    p.reset();
    double e = 0, q = 0;
    // The order swaps every iteration, so that neither block always runs on a warm cache.
    for (int part = 0; part < 2; ++part) {
      const bool executive = (part == 0) == executive_first;
      const auto t0 = Clock::now();
      if (executive) {
        for (int k = 0; k < kBlock; ++k) s->executive().tick();
      } else {
        for (int k = 0; k < kBlock; ++k) p.hardware.write(p.tau);
      }
      (executive ? e : q) = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    executive_first = !executive_first;
    exec_s += e;
    plant_s += q;
    ticks += kBlock;
    block_ratios.push_back(e / q);
    state.SetIterationTime(e + q);
  }
  state.counters["ratio"] = exec_s / plant_s;
  // The median over block pairs shrugs off a block that another process interrupted.
  std::nth_element(block_ratios.begin(), block_ratios.begin() + block_ratios.size() / 2,
                   block_ratios.end());
  state.counters["ratio_block_median"] = block_ratios[block_ratios.size() / 2];
  state.counters["executive_us_per_tick"] = 1e6 * exec_s / static_cast<double>(ticks);
  state.counters["plant_us_per_tick"] = 1e6 * plant_s / static_cast<double>(ticks);
  state.counters["enabled"] = s->supervisor().state() == armrehab::safety::SafetyState::kEnabled;
}
BENCHMARK(BM_ExecutiveOverhead)->UseManualTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
