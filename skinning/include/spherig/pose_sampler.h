// Sampling clips into poses. Per-frame code: nothing here allocates except make_pose.
//
// Times are in seconds on the clip's own time axis (the key times as stored in the file; a
// clip may start after 0). kClamp holds the first/last values outside [start, start +
// duration]; kLoop wraps the time into that interval. Nodes that no channel drives keep
// their rest transform (for matrix nodes: the exact stored matrix).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>

#include "spherig/character.h"
#include "spherig/clip.h"
#include "spherig/transform.h"

namespace spherig {

enum class TimeWrap : uint8_t { kClamp, kLoop };

// A posed skeleton: per skeleton node its local transform and model-space (world) matrix,
// per skin slot its skinning matrix world(slot.node) * slot.inverse_bind.
struct Pose {
  std::vector<Transform> local;
  std::vector<glm::mat4> world;
  std::vector<glm::mat4> skinning;
  std::vector<uint8_t> animated;  // per node: some channel drove it in the last sample
};

// A pose sized for `character`, holding its rest pose. The only allocating call here.
Pose make_pose(const Character& character);

// Evaluates `channel` at `time` (clamped to its own keys) into out[0..width): 3 floats for
// translation/scale, 4 (x, y, z, w; unit length) for rotation.
void sample_channel(const Channel& channel, float time, float* out);

// Maps `time` onto [clip.start, clip.start + clip.duration] by clamping or wrapping.
float clip_time(const Clip& clip, float time, TimeWrap wrap);

// Fills `pose` for `clip` at `time`; clip == nullptr gives the rest pose (every node at its
// rest transform). `pose` must come from make_pose(character). Allocates nothing.
void sample_pose(const Character& character, const Clip* clip, float time, TimeWrap wrap, Pose& pose);

// Recomputes pose.world and pose.skinning from pose.local (e.g. after editing local
// transforms by hand). Nodes with animated[i] == 0 use their rest matrix.
void update_pose_matrices(const Character& character, Pose& pose);

}  // namespace spherig
