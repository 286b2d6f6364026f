// Crowds: one call refits and queries many characters per frame on all cores (oneTBB work
// stealing inside a task arena of a chosen size). Each character is a RigInstance whose
// joint_matrices() the engine wrote beforehand; instances are independent, so the results
// are the same bits for any thread count and any schedule (tested with 1 and 2 threads).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <type_traits>

#include "spherig/result.h"
#include "spherig/rig_instance.h"

namespace spherig {

class CrowdUpdater {
 public:
  // threads = 0: every hardware thread. The arena's worker threads start lazily.
  explicit CrowdUpdater(uint32_t threads = 0);
  ~CrowdUpdater();
  CrowdUpdater(CrowdUpdater&&) noexcept;
  CrowdUpdater& operator=(CrowdUpdater&&) noexcept;

  // Most threads an update uses.
  uint32_t threads() const;

  // RigInstance::update() on every instance, in parallel; blocks until all are done. Every
  // instance is updated even when some fail (see each one's status()); the error names the
  // lowest failing index ("characters[i]: ..."). Allocates nothing of its own when all succeed.
  // Not re-entrant: one update at a time per CrowdUpdater; instances must be distinct objects.
  Status update(std::span<RigInstance> instances);
  // The same, but each instance is first handed to prepare(i, instances[i]) by the task that
  // then updates it, e.g. to write its joint_matrices(): the writes run in parallel too, and the
  // matrices are still in that core's cache when skinning reads them (with update(instances)
  // the caller's copy is serial and, for a crowd larger than the caches, goes to memory and back).
  // prepare is called concurrently for distinct instances; it should not allocate.
  template <typename Prepare>
  Status update(std::span<RigInstance> instances, Prepare&& prepare) {
    using F = std::remove_reference_t<Prepare>;
    return run(instances, [](void* f, size_t i, RigInstance& r) { (*static_cast<F*>(f))(i, r); },
               const_cast<void*>(static_cast<const void*>(std::addressof(prepare))));
  }

 private:
  // Both updates: prepare (may be null) called with `context` before each instance's update().
  Status run(std::span<RigInstance> instances, void (*prepare)(void*, size_t, RigInstance&), void* context);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spherig
