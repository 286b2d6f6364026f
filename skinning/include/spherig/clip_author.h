// Contact clips for any humanoid (issue 10): the four clips of the default character — walk,
// clap (palm on palm), hands_on_hips (palms on the hips), cross_arms (forearm over forearm) —
// authored for a character whose rig regions.h recognises as humanoid, by solving joint
// rotations (two-bone IK for the arms, a hand orientation from the hand's own geometry) so
// that the contacts happen on that body's skin: each contact pose is found by bisection on a
// one-parameter approach (palm gap, palm-to-hip offset, forearm separation) until the exact
// triangle-level contact (exact_contact.h, τ = 0) just starts, then driven a little further
// (kPenetration of the rest-pose diagonal) so that the skins overlap at the key frame.
//
// Conventions read from the character: up is model +Y (glTF); forward is the horizontal
// direction from the ankles to the toes (the feet's vertex centroids); the character's left is
// up × forward. Every contact clip starts in the rest pose, free of the named contact.
#pragma once

#include <string>
#include <vector>

#include "spherig/character.h"
#include "spherig/character_gltf_writer.h"
#include "spherig/result.h"

namespace spherig {

struct AuthoredClip {
  Clip clip;                // rotation channels only (LINEAR), keys at i / fps from 0
  ClipContactNote contact;  // contact.clip empty for walk
  float key_time = -1.0f;   // when the named regions touch; -1 for walk
  // The approach parameter at first contact (model units): clap, the palm point's distance
  // from the midline; hands_on_hips, the palm point's offset outside the hip point (the
  // smaller side); cross_arms, half the vertical separation of the wrists.
  double search_parameter = 0.0;
  std::string summary;      // for people: " (left_hand on right_hand at 1.30 s; first contact at ...)"
};

struct ClipAuthorOptions {
  float fps = 30.0f;           // key rate, > 0
  float penetration = 0.002f;  // how far past first contact the key pose goes, × rest diagonal
};

// walk, clap, hands_on_hips, cross_arms, in that order. Errors: the rig is not humanoid or not
// upright (shoulders less than 20 % of the height above the hips), an
// arm chain (upper arm → forearm → hand) or leg chain is missing, a contact that the approach
// cannot bring about (e.g. arms too short to reach), fps <= 0.
Result<std::vector<AuthoredClip>> author_clips(const Character& character, const ClipAuthorOptions& options = {});

}  // namespace spherig
