// Body regions from the skeleton (DESIGN.md §2): every joint gets a region (torso, head, each
// upper arm / forearm / hand, each thigh / shin / foot), recognised from common rig names
// (Mixamo, VRM/Unity humanoid, MakeHuman, Blender rigify, the glTF samples); joints that no
// name explains form one region per bone chain. Triangles take the region of their dominant
// joint.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

namespace spherig {

enum class BodyPart : uint8_t { kTorso, kHead, kUpperArm, kForearm, kHand, kThigh, kShin, kFoot, kChain };
enum class Side : uint8_t { kCenter, kLeft, kRight };

// One region: a body part on one side, or an unrecognised bone chain.
struct Region {
  std::string name;          // "torso", "left_forearm", "chain_Tail01", ...
  BodyPart part = BodyPart::kChain;
  Side side = Side::kCenter;
  uint32_t first_joint = 0;  // the region's joint closest to the root (skeleton node index)
  int32_t parent = -1;       // region holding first_joint's parent, -1 for the root region
};

// Regions and the region of every skeleton node.
struct RegionMap {
  std::vector<Region> regions;            // humanoid parts first in BodyPart order, then chains
  std::vector<uint32_t> joint_region;     // per skeleton node
  bool humanoid = false;                  // torso, head, two arms and two legs were recognised
};

// Classifies the joints of a skeleton whose nodes are in parent-before-child order
// (parents[j] < j, -1 for roots). names.size() must equal parents.size().
RegionMap classify_joints(std::span<const std::string> names, std::span<const int32_t> parents);

// The region of each triangle: the region whose joints carry the largest summed skin weight
// over the triangle's three vertices (ties: the lowest region id). `joints`/`weights` hold
// `influences` entries per vertex; joint ids index `slot_node` (skin slot -> skeleton node).
std::vector<uint32_t> label_triangles(std::span<const glm::uvec3> triangles, uint32_t influences,
                                      std::span<const uint16_t> joints, std::span<const float> weights,
                                      std::span<const uint32_t> slot_node, const RegionMap& map);

// Lower-case words of a joint name: "mixamorig:LeftForeArm" -> {mixamorig, left, fore, arm};
// splits at non-alphanumerics, lower→upper case and letter↔digit changes.
std::vector<std::string> name_words(std::string_view name);

}  // namespace spherig
