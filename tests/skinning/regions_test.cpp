#include "spherig/regions.h"

#include <gtest/gtest.h>

#include <map>

namespace spherig {
namespace {

struct Rig {
  std::vector<std::string> names;
  std::vector<int32_t> parents;
  int32_t add(const std::string& name, int32_t parent) {
    names.push_back(name);
    parents.push_back(parent);
    return int32_t(names.size()) - 1;
  }
  // Region name of each joint, by joint name.
  std::map<std::string, std::string> regions() const {
    const RegionMap map = classify_joints(names, parents);
    std::map<std::string, std::string> out;
    for (size_t j = 0; j < names.size(); ++j) out[names[j]] = map.regions[map.joint_region[j]].name;
    return out;
  }
};

// A humanoid with the given names: hips, spine, chest, neck, head, then per side
// shoulder?, upper arm, forearm, hand, thigh, shin, foot (empty name = joint absent).
Rig humanoid(const std::string& prefix, const std::vector<std::string>& center,
             const std::vector<std::string>& left_arm, const std::vector<std::string>& right_arm,
             const std::vector<std::string>& left_leg, const std::vector<std::string>& right_leg) {
  Rig rig;
  int32_t parent = -1, chest = -1, hips = -1;
  for (size_t i = 0; i < center.size(); ++i) {
    parent = rig.add(prefix + center[i], parent);
    if (i == 0) hips = parent;
    if (i == 2) chest = parent;
  }
  for (const auto* chain : {&left_arm, &right_arm}) {
    int32_t p = chest;
    for (const auto& n : *chain) p = rig.add(prefix + n, p);
  }
  for (const auto* chain : {&left_leg, &right_leg}) {
    int32_t p = hips;
    for (const auto& n : *chain) p = rig.add(prefix + n, p);
  }
  return rig;
}

TEST(NameWords, SplitsCaseDigitsAndSeparators) {
  EXPECT_EQ(name_words("mixamorig:LeftForeArm"), (std::vector<std::string>{"mixamorig", "left", "fore", "arm"}));
  EXPECT_EQ(name_words("upperarm01.L"), (std::vector<std::string>{"upperarm", "01", "l"}));
  EXPECT_EQ(name_words("Skeleton_arm_joint_L__4_"), (std::vector<std::string>{"skeleton", "arm", "joint", "l", "4"}));
  EXPECT_TRUE(name_words("").empty());
}

TEST(Regions, MixamoGenericLegIsTheShin) {
  const Rig rig = humanoid("mixamorig:", {"Hips", "Spine", "Spine1", "Neck", "Head"},
                           {"LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftHandIndex1"},
                           {"RightShoulder", "RightArm", "RightForeArm", "RightHand"},
                           {"LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase"},
                           {"RightUpLeg", "RightLeg", "RightFoot"});
  auto r = rig.regions();
  EXPECT_EQ(r["mixamorig:Hips"], "torso");
  EXPECT_EQ(r["mixamorig:LeftShoulder"], "torso");
  EXPECT_EQ(r["mixamorig:LeftArm"], "left_upper_arm");
  EXPECT_EQ(r["mixamorig:LeftForeArm"], "left_forearm");
  EXPECT_EQ(r["mixamorig:LeftHandIndex1"], "left_hand");
  EXPECT_EQ(r["mixamorig:LeftUpLeg"], "left_thigh");
  EXPECT_EQ(r["mixamorig:LeftLeg"], "left_shin");
  EXPECT_EQ(r["mixamorig:LeftToeBase"], "left_foot");
  EXPECT_EQ(r["mixamorig:RightLeg"], "right_shin");
  EXPECT_EQ(r["mixamorig:Head"], "head");
  EXPECT_TRUE(classify_joints(rig.names, rig.parents).humanoid);
}

TEST(Regions, VrmAndUnityHumanoidNames) {
  const Rig rig = humanoid("", {"Hips", "Spine", "Chest", "UpperChest", "Neck", "Head"},
                           {"LeftShoulder", "LeftUpperArm", "LeftLowerArm", "LeftHand"},
                           {"RightShoulder", "RightUpperArm", "RightLowerArm", "RightHand"},
                           {"LeftUpperLeg", "LeftLowerLeg", "LeftFoot", "LeftToes"},
                           {"RightUpperLeg", "RightLowerLeg", "RightFoot", "RightToes"});
  auto r = rig.regions();
  EXPECT_EQ(r["UpperChest"], "torso");
  EXPECT_EQ(r["LeftLowerArm"], "left_forearm");
  EXPECT_EQ(r["RightUpperLeg"], "right_thigh");
  EXPECT_EQ(r["RightLowerLeg"], "right_shin");
  EXPECT_EQ(r["LeftToes"], "left_foot");
  const RegionMap map = classify_joints(rig.names, rig.parents);
  EXPECT_TRUE(map.humanoid);
  EXPECT_EQ(map.regions.size(), 14u);
}

TEST(Regions, VroidAndRigifyPrefixesAreIgnored) {
  auto r = humanoid("", {"J_Bip_C_Hips", "J_Bip_C_Spine", "J_Bip_C_Chest", "J_Bip_C_Neck", "J_Bip_C_Head"},
                    {"J_Bip_L_Shoulder", "J_Bip_L_UpperArm", "J_Bip_L_LowerArm", "J_Bip_L_Hand"},
                    {"DEF-upper_arm.R", "DEF-forearm.R", "DEF-hand.R"}, {"DEF-thigh.L", "DEF-shin.L", "DEF-foot.L"},
                    {"J_Bip_R_UpperLeg", "J_Bip_R_LowerLeg", "J_Bip_R_Foot"})
               .regions();
  EXPECT_EQ(r["J_Bip_L_UpperArm"], "left_upper_arm");
  EXPECT_EQ(r["J_Bip_L_Hand"], "left_hand");
  EXPECT_EQ(r["DEF-forearm.R"], "right_forearm");
  EXPECT_EQ(r["DEF-shin.L"], "left_shin");
  EXPECT_EQ(r["J_Bip_R_Foot"], "right_foot");
}

TEST(Regions, GltfSampleChainsAreStagedByDepth) {
  // RiggedFigure / CesiumMan naming: numbered arm and leg joints, no part words.
  const Rig rig = humanoid("", {"torso_joint_1", "torso_joint_2", "torso_joint_3", "neck_joint_1", "neck_joint_2"},
                           {"arm_joint_L_1", "arm_joint_L_2", "arm_joint_L_3"},
                           {"arm_joint_R_1", "arm_joint_R_2", "arm_joint_R_3"},
                           {"leg_joint_L_1", "leg_joint_L_2", "leg_joint_L_3", "leg_joint_L_5"},
                           {"leg_joint_R_1", "leg_joint_R_2", "leg_joint_R_3", "leg_joint_R_5"});
  auto r = rig.regions();
  EXPECT_EQ(r["torso_joint_3"], "torso");
  EXPECT_EQ(r["neck_joint_2"], "head");
  EXPECT_EQ(r["arm_joint_L_1"], "left_upper_arm");
  EXPECT_EQ(r["arm_joint_L_2"], "left_forearm");
  EXPECT_EQ(r["arm_joint_L_3"], "left_hand");
  EXPECT_EQ(r["leg_joint_R_1"], "right_thigh");
  EXPECT_EQ(r["leg_joint_R_2"], "right_shin");
  EXPECT_EQ(r["leg_joint_R_5"], "right_foot");
  EXPECT_TRUE(classify_joints(rig.names, rig.parents).humanoid);
}

TEST(Regions, MakeHumanNamesAndFaceBones) {
  const Rig rig = humanoid("", {"root", "spine05", "spine03", "neck01", "head"},
                           {"clavicle.L", "shoulder01.L", "upperarm01.L", "lowerarm01.L", "wrist.L", "finger1-1.L"},
                           {"clavicle.R", "upperarm01.R", "upperarm02.R", "lowerarm01.R", "lowerarm02.R", "wrist.R"},
                           {"upperleg01.L", "upperleg02.L", "lowerleg01.L", "foot.L", "toe1-1.L"},
                           {"upperleg01.R", "lowerleg01.R", "lowerleg02.R", "foot.R"});
  Rig with_face = rig;
  with_face.add("levator02.L", 4);  // under "head"
  auto r = with_face.regions();
  EXPECT_EQ(r["root"], "torso");  // armature root above the spine
  EXPECT_EQ(r["shoulder01.L"], "torso");
  EXPECT_EQ(r["upperarm02.R"], "right_upper_arm");
  EXPECT_EQ(r["lowerarm02.R"], "right_forearm");
  EXPECT_EQ(r["finger1-1.L"], "left_hand");
  EXPECT_EQ(r["upperleg02.L"], "left_thigh");
  EXPECT_EQ(r["toe1-1.L"], "left_foot");
  EXPECT_EQ(r["levator02.L"], "head");
}

TEST(Regions, QuadrupedTailBecomesItsOwnChain) {
  // Fox naming: front legs named as arms, a tail no vocabulary knows.
  Rig rig;
  const int32_t root = rig.add("_rootJoint", -1);
  const int32_t hip = rig.add("b_Hip_01", root);
  const int32_t spine = rig.add("b_Spine01_02", hip);
  const int32_t tail = rig.add("b_Tail01_012", hip);
  rig.add("b_Tail02_013", tail);
  const int32_t neck = rig.add("b_Neck_04", spine);
  rig.add("b_Head_05", neck);
  const int32_t leg = rig.add("b_LeftLeg01_015", hip);
  const int32_t leg2 = rig.add("b_LeftLeg02_016", leg);
  rig.add("b_LeftFoot01_017", leg2);
  auto r = rig.regions();
  EXPECT_EQ(r["_rootJoint"], "torso");
  EXPECT_EQ(r["b_Tail01_012"], "chain_b_Tail01_012");
  EXPECT_EQ(r["b_Tail02_013"], "chain_b_Tail01_012");
  EXPECT_EQ(r["b_LeftLeg01_015"], "left_thigh");
  EXPECT_EQ(r["b_LeftLeg02_016"], "left_shin");
  EXPECT_EQ(r["b_LeftFoot01_017"], "left_foot");
  EXPECT_FALSE(classify_joints(rig.names, rig.parents).humanoid);
}

TEST(Regions, UnnamedSkeletonFallsBackToOneRegionPerBoneChain) {
  // root -> a -> b (branch) -> {c -> d, e}: chains {root,a,b}, {c,d}, {e}.
  const std::vector<std::string> names(6, "");
  const std::vector<int32_t> parents = {-1, 0, 1, 2, 3, 2};
  const RegionMap map = classify_joints(names, parents);
  ASSERT_EQ(map.regions.size(), 3u);
  EXPECT_EQ(map.joint_region[0], map.joint_region[2]);
  EXPECT_EQ(map.joint_region[3], map.joint_region[4]);
  EXPECT_NE(map.joint_region[3], map.joint_region[5]);
  EXPECT_NE(map.joint_region[0], map.joint_region[3]);
  EXPECT_EQ(map.regions[map.joint_region[3]].parent, int32_t(map.joint_region[2]));
  EXPECT_FALSE(map.humanoid);
}

TEST(Regions, RegionParentsFollowTheSkeleton) {
  const Rig rig = humanoid("", {"Hips", "Spine", "Chest", "Neck", "Head"}, {"LeftUpperArm", "LeftLowerArm", "LeftHand"},
                           {"RightUpperArm", "RightLowerArm", "RightHand"}, {"LeftUpperLeg", "LeftLowerLeg", "LeftFoot"},
                           {"RightUpperLeg", "RightLowerLeg", "RightFoot"});
  const RegionMap map = classify_joints(rig.names, rig.parents);
  std::map<std::string, std::string> parent_of;
  for (const Region& r : map.regions) parent_of[r.name] = r.parent < 0 ? "" : map.regions[r.parent].name;
  EXPECT_EQ(parent_of["torso"], "");
  EXPECT_EQ(parent_of["left_hand"], "left_forearm");
  EXPECT_EQ(parent_of["left_forearm"], "left_upper_arm");
  EXPECT_EQ(parent_of["left_upper_arm"], "torso");
  EXPECT_EQ(parent_of["right_foot"], "right_shin");
  EXPECT_EQ(parent_of["head"], "torso");
}

TEST(LabelTriangles, DominantSummedWeightWins) {
  const Rig rig = humanoid("", {"Hips", "Spine", "Chest", "Neck", "Head"}, {}, {}, {}, {});
  const RegionMap map = classify_joints(rig.names, rig.parents);  // torso(0..2), head(3..4)
  const std::vector<glm::uvec3> tris = {{0, 1, 2}, {1, 2, 3}};
  // 2 influences per vertex; slots are skeleton nodes 0 (Hips) and 4 (Head).
  const std::vector<uint32_t> slot_node = {0, 4};
  const std::vector<uint16_t> joints = {0, 1, 0, 1, 0, 1, 1, 0};
  const std::vector<float> weights = {0.9f, 0.1f, 0.6f, 0.4f, 0.2f, 0.8f, 1.0f, 0.0f};
  const auto labels = label_triangles(tris, 2, joints, weights, slot_node, map);
  EXPECT_EQ(map.regions[labels[0]].name, "torso");  // torso 1.7 vs head 1.3
  EXPECT_EQ(map.regions[labels[1]].name, "head");   // torso 0.8 vs head 2.2
}

}  // namespace
}  // namespace spherig
