// Character model tests: the joint-node-to-slot lookup that rigid refits and direction offsets
// share.
#include "spherig/character.h"

#include <gtest/gtest.h>

namespace spherig {
namespace {

// Node 5 is a joint of two skins (slots 0 and 2), node 3 of one (slot 1), node 7 of none.
Character two_skins_sharing_a_node() {
  Character c;
  c.slots = {SkinSlot{5, 0, 0}, SkinSlot{3, 0, 1}, SkinSlot{5, 1, 0}};
  return c;
}

TEST(Character, FirstSlotIsTheLowestSlotOfTheNode) {
  const Character c = two_skins_sharing_a_node();
  EXPECT_EQ(first_slot(c, 5), 0u);
  EXPECT_EQ(first_slot(c, 3), 1u);
}

TEST(Character, FirstSlotOfANodeThatIsNoJointIsEmpty) {
  const Character c = two_skins_sharing_a_node();
  EXPECT_FALSE(first_slot(c, 7).has_value());
  EXPECT_FALSE(first_slot(Character{}, 0).has_value());
}

}  // namespace
}  // namespace spherig
