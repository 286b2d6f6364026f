// Steady-state queries allocate nothing (global operator new counted by tests/support).
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "lib/test_collision.h"
#include "support/allocation_counter.h"
#include "spherig/sphere_collider.h"

namespace spherig {
namespace {

TEST(SphereColliderAllocations, TheCounterSeesAllocations) {
  const uint64_t before = test::allocation_count();
  std::vector<int>* v = new std::vector<int>(10);
  const uint64_t after = test::allocation_count();
  delete v;
  EXPECT_GE(after - before, 1u);
}

TEST(SphereColliderAllocations, SteadyStateQueriesAllocateNothing) {
  test::SphereLayout l = test::body_layout(300, 1);
  const CollisionFilter filter = CollisionFilter::create(test::kHumanoidParents).value();
  for (BroadPhase bp : {BroadPhase::kRegionBoxes, BroadPhase::kAllowedPairs, BroadPhase::kAllPairs})
  for (float skin : {0.0f, 0.02f}) {  // coherence: lists kept and built again (steps of 0.01 y)
    SphereCollider c = SphereCollider::create(l.regions, l.joints, filter, bp).value();
    ASSERT_TRUE(c.set_coherence(skin).ok());
    std::vector<Contact> contacts(c.contact_bound()), few(3);
    std::vector<RegionPairContact> summary(c.region_pair_bound());
    const std::vector<Sphere> ws = {{{0.3f, 1.4f, 0.0f}, 0.2f}};
    const std::vector<Capsule> wc = {{{-1, 1.0f, 0}, {1, 1.0f, 0}, 0.1f}};
    std::vector<Contact> world(c.world_contact_bound(ws.size(), wc.size()));
    std::vector<Sphere> frame = l.spheres;
    uint64_t found = 0;
    if (!c.collide_self(frame, {}, contacts, summary).ok()) FAIL();
    const uint64_t before = test::allocation_count();
    for (int f = 0; f < 20; ++f) {
      for (Sphere& s : frame) s.center.x += (f % 2 ? 0.01f : -0.01f) * s.center.y;
      for (ContactMode mode : {ContactMode::kAll, ContactMode::kAny, ContactMode::kDeepestPerRegionPair}) {
        found += c.collide_self(frame, {.mode = mode}, contacts, summary).value().contacts_found;
        found += c.collide_self(frame, {.mode = mode, .margin = 0.01f}, few, {}).value().contacts_found;  // truncating
      }
      found += c.collide_world(frame, ws, wc, {}, world).value().contacts_found;
    }
    const uint64_t allocations = test::allocation_count() - before;
    EXPECT_EQ(allocations, 0u);
    EXPECT_GT(found, 0u);
  }
}

TEST(SphereColliderAllocations, ACopysFirstQueriesAllocateNothing) {
  // A copy (constructed or assigned) keeps the scratch sized at create: no warm-up frame.
  test::SphereLayout l = test::body_layout(300, 1);
  const CollisionFilter filter = CollisionFilter::create(test::kHumanoidParents).value();
  const SphereCollider original = SphereCollider::create(l.regions, l.joints, filter).value();
  SphereCollider constructed(original);
  SphereCollider assigned;
  assigned = original;
  for (SphereCollider* c : {&constructed, &assigned}) {
    std::vector<Contact> contacts(c->contact_bound());
    std::vector<RegionPairContact> summary(c->region_pair_bound());
    // One sphere of each region of the first tested pair moved onto the other: a contact.
    std::vector<Sphere> frame = l.spheres;
    const RegionPair pair = c->filter().allowed_pairs().front();
    const auto in = [&](uint32_t region) {
      return uint32_t(std::find(l.regions.begin(), l.regions.end(), region) - l.regions.begin());
    };
    frame[in(pair.b)].center = frame[in(pair.a)].center;
    uint64_t found = 0;
    const uint64_t before = test::allocation_count();
    for (ContactMode mode : {ContactMode::kDeepestPerRegionPair, ContactMode::kAll, ContactMode::kAny})
      found += c->collide_self(frame, {.mode = mode}, contacts, summary).value().contacts_found;
    EXPECT_EQ(test::allocation_count() - before, 0u);
    EXPECT_GT(found, 0u);
  }
}

}  // namespace
}  // namespace spherig
