// The default character's four clips, sampled at 30 frames per second: `walk` (a loop, no
// self-contact), and three contact clips whose arm poses come from two-bone IK against points
// on this body: `clap` (palm on palm), `hands_on_hips` (palm on pelvis), `cross_arms`
// (forearm over forearm). Each contact clip starts in the T-pose, free of contact.
#pragma once

#include <string>
#include <vector>

#include "make_humanoid/body_shape.h"
#include "make_humanoid/pose.h"

namespace spherig::humanoid {

constexpr double kClipFps = 30.0;

struct Clip {
  std::string name;
  std::vector<Pose> frames;  // frame i at time i / kClipFps; quaternion keys hemisphere-consistent
  int key_frame = -1;        // a frame where the clip's contact holds; -1 for none (walk)
  double duration() const { return double(frames.size() - 1) / kClipFps; }
};

// walk, clap, hands_on_hips, cross_arms, in that order.
std::vector<Clip> make_clips(const Skeleton& skeleton, const BodyShape& shape);

}  // namespace spherig::humanoid
