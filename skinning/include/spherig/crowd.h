// Crowds: one call refits and queries many characters per frame on all cores (oneTBB work
// stealing inside a task arena of a chosen size). Each character is a RigInstance whose
// joint_matrices() the engine wrote beforehand; instances are independent, so the results
// are the same bits for any thread count and any schedule (tested with 1 and 2 threads).
#pragma once

#include <cstdint>
#include <memory>
#include <span>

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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spherig
