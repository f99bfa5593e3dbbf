// Frame sequences (scene/frame_pattern.h): '#' runs, padding, ranges.
#include <gtest/gtest.h>

#include "scene/frame_pattern.h"
#include "scene/scene.h"

using namespace ember;

TEST(FramePattern, SubstitutesThePaddedFrameNumber) {
  EXPECT_TRUE(hasFramePattern("fire.####.vdb"));
  EXPECT_FALSE(hasFramePattern("fire.0001.vdb"));
  EXPECT_EQ(substituteFrame("fire.####.vdb", 12), "fire.0012.vdb");
  EXPECT_EQ(substituteFrame("fire.#.vdb", 12345), "fire.12345.vdb");
  EXPECT_EQ(substituteFrame("/a/b#/fire_##.vdb", 3), "/a/b#/fire_03.vdb");  // the last run is the frame
  EXPECT_EQ(substituteFrame("fire.###.vdb", -4), "fire.-004.vdb");
  EXPECT_EQ(substituteFrame("still.vdb", 7), "still.vdb");
}

TEST(FramePattern, ParsesRangesAndRefusesBadOnes) {
  EXPECT_EQ(parseFrameRange("--frames", "1-48"), std::make_pair(1, 48));
  EXPECT_EQ(parseFrameRange("--frames", "7"), std::make_pair(7, 7));
  EXPECT_EQ(parseFrameRange("--frames", "-2-3"), std::make_pair(-2, 3));
  for (const char* bad : {"", "a-b", "5-2", "1-", "1-2-3", "1.5"}) EXPECT_THROW(parseFrameRange("--frames", bad), InputError) << bad;
}
