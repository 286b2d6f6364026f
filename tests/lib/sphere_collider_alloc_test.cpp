// Steady-state queries allocate nothing. Own executable (collision_alloc_tests): it replaces
// the global operator new to count allocations, which lib_tests must not see.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "lib/test_collision.h"
#include "spherig/sphere_collider.h"

namespace {
std::atomic<uint64_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
// gcc 12 sees free() after the inlined replacement new as a mismatch; here they do pair up.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace spherig {
namespace {

TEST(SphereColliderAllocations, TheCounterSeesAllocations) {
  const uint64_t before = g_allocations.load();
  std::vector<int>* v = new std::vector<int>(10);
  const uint64_t after = g_allocations.load();
  delete v;
  EXPECT_EQ(after - before, 2u);
}

TEST(SphereColliderAllocations, SteadyStateQueriesAllocateNothing) {
  test::SphereLayout l = test::body_layout(300, 1);
  const CollisionFilter filter = CollisionFilter::create(test::kHumanoidParents).value();
  for (BroadPhase bp : {BroadPhase::kRegionBoxes, BroadPhase::kAllPairs}) {
    SphereCollider c = SphereCollider::create(l.regions, l.joints, filter, bp).value();
    std::vector<Contact> contacts(c.contact_bound()), few(3);
    std::vector<RegionPairContact> summary(c.region_pair_bound());
    const std::vector<Sphere> ws = {{{0.3f, 1.4f, 0.0f}, 0.2f}};
    const std::vector<Capsule> wc = {{{-1, 1.0f, 0}, {1, 1.0f, 0}, 0.1f}};
    std::vector<Contact> world(c.world_contact_bound(ws.size(), wc.size()));
    std::vector<Sphere> frame = l.spheres;
    uint64_t found = 0;
    if (!c.collide_self(frame, {}, contacts, summary).ok()) FAIL();
    const uint64_t before = g_allocations.load();
    for (int f = 0; f < 20; ++f) {
      for (Sphere& s : frame) s.center.x += (f % 2 ? 0.01f : -0.01f) * s.center.y;
      for (ContactMode mode : {ContactMode::kAll, ContactMode::kAny, ContactMode::kDeepestPerRegionPair}) {
        found += c.collide_self(frame, {.mode = mode}, contacts, summary).value().contacts_found;
        found += c.collide_self(frame, {.mode = mode, .margin = 0.01f}, few, {}).value().contacts_found;  // truncating
      }
      found += c.collide_world(frame, ws, wc, {}, world).value().contacts_found;
    }
    const uint64_t allocations = g_allocations.load() - before;
    EXPECT_EQ(allocations, 0u);
    EXPECT_GT(found, 0u);
  }
}

}  // namespace
}  // namespace spherig
