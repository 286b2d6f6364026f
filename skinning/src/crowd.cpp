// Crowd update: a parallel_for over independent RigInstances in a oneTBB task arena.
#include "spherig/crowd.h"

#include <atomic>
#include <string>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace spherig {

struct CrowdUpdater::Impl {
  explicit Impl(int threads) : arena(threads) {}
  tbb::task_arena arena;
  // Replays last frame's split: each thread gets the characters it had, still in its caches.
  tbb::affinity_partitioner partitioner;
};

CrowdUpdater::CrowdUpdater(uint32_t threads) {
  const uint32_t hw = std::max(1u, std::thread::hardware_concurrency());
  impl_ = std::make_unique<Impl>(int(threads == 0 ? hw : threads));
}
CrowdUpdater::~CrowdUpdater() = default;
CrowdUpdater::CrowdUpdater(CrowdUpdater&&) noexcept = default;
CrowdUpdater& CrowdUpdater::operator=(CrowdUpdater&&) noexcept = default;

uint32_t CrowdUpdater::threads() const { return uint32_t(impl_->arena.max_concurrency()); }

Status CrowdUpdater::update(std::span<RigInstance> instances) { return run(instances, nullptr, nullptr); }

Status CrowdUpdater::run(std::span<RigInstance> instances, void (*prepare)(void*, size_t, RigInstance&),
                         void* context) {
  std::atomic<size_t> first_failure{instances.size()};
  impl_->arena.execute([&] {
    // Grain 1: a character is tens of microseconds of work, far above a task's cost.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, instances.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        if (prepare) prepare(context, i, instances[i]);
        if (!instances[i].update()) {
          size_t seen = first_failure.load();
          while (i < seen && !first_failure.compare_exchange_weak(seen, i)) {
          }
        }
      }
    }, impl_->partitioner);
  });
  const size_t bad = first_failure.load();
  if (bad == instances.size()) return {};
  return Error{"characters[" + std::to_string(bad) + "]: " + instances[bad].status().message()};
}

}  // namespace spherig
