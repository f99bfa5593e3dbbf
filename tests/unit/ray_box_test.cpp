// clip_to_box (shared/ray_box.h), the slab test every tracking walk clips with.
#include <gtest/gtest.h>

#include "shared/ray_box.h"

using namespace ember::gpu;

TEST(RayBox, ClipsToTheBox) {
  vec2 s = clip_to_box(vec3(-1, 0.5f, 0.5f), vec3(1, 0, 0), vec3(0), vec3(1), 0.0f, 100.0f);
  EXPECT_FLOAT_EQ(s.x, 1.0f);
  EXPECT_FLOAT_EQ(s.y, 2.0f);
  s = clip_to_box(vec3(-1, 2.0f, 0.5f), vec3(1, 0, 0), vec3(0), vec3(1), 0.0f, 100.0f);  // parallel, outside
  EXPECT_GE(s.x, s.y);
}

// An empty box (lo > hi, as an empty active box is packed) clips to nothing. The
// slab test alone swapped the bounds and returned the box [hi, lo], so rays paid
// null collisions through a whole brick whose sigma_t is 0.
TEST(RayBox, EmptyBoxGivesAnEmptySpan) {
  for (vec3 d : {vec3(1, 0, 0), vec3(0.6f, 0.48f, 0.64f), vec3(-0.3f, 0.9f, 0.3f)}) {
    vec2 s = clip_to_box(vec3(-4.0f) * d + vec3(3.5f), d, vec3(7.5f), vec3(-0.5f), 0.0f, 100.0f);
    EXPECT_GE(s.x, s.y) << d.x << " " << d.y << " " << d.z;
  }
  vec2 s = clip_to_box(vec3(0.5f, 0.5f, -1), vec3(0, 0, 1), vec3(0, 0, 0), vec3(1, 1, -1), 0.0f, 100.0f);
  EXPECT_GE(s.x, s.y);
}
