// Unit tests of the progress-bar text (formatProgress / formatDuration).
#include <gtest/gtest.h>

#include <string>

#include "app_support.h"

namespace lsvdag::app {
namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(ProgressFormat, VoxelizeMidwayWithVoxels) {
  Progress p{"voxelize", 5, 10};
  p.voxels = 25'000'000;
  const std::string line = formatProgress(p, 10.0, 41.0);
  EXPECT_EQ(line,
            "voxelize   [###############...............]  50.0% chunk 5/10  2.5 M voxels/s  "
            "ETA 10s  41.0s");
  EXPECT_TRUE(contains(line, "chunk 5/10")) << line;
  EXPECT_TRUE(contains(line, "voxels/s")) << line;
  EXPECT_TRUE(contains(line, "ETA 10s")) << line;
  EXPECT_EQ(line.find('\r'), std::string::npos);
  EXPECT_EQ(line.find('\x1b'), std::string::npos);
  EXPECT_LT(line.size(), 110u);
}

TEST(ProgressFormat, ExampleLineStaysShort) {
  Progress p{"voxelize", 1234, 3956};
  p.voxels = 504'300'000;
  const std::string line = formatProgress(p, 41.0, 41.0);
  EXPECT_TRUE(contains(line, " 31.2% chunk 1234/3956  12.3 M voxels/s  ETA 1m30s  41.0s")) << line;
  EXPECT_LT(line.size(), 110u);
}

TEST(ProgressFormat, RateSuffixes) {
  Progress p{"voxelize", 1, 2};
  p.voxels = 500;
  EXPECT_TRUE(contains(formatProgress(p, 1.0, 1.0), "  500.0 voxels/s")) << formatProgress(p, 1, 1);
  p.voxels = 12'300;
  EXPECT_TRUE(contains(formatProgress(p, 1.0, 1.0), "  12.3 K voxels/s"));
  p.voxels = 4'560'000'000;
  EXPECT_TRUE(contains(formatProgress(p, 2.0, 2.0), "  2.3 G voxels/s"));
}

TEST(ProgressFormat, MinutesEta) {
  // 13 s for 1 of 6 chunks: 5 more take 65 s.
  const std::string line = formatProgress(Progress{"voxelize", 1, 6}, 13.0, 20.0);
  EXPECT_TRUE(contains(line, "ETA 1m05s")) << line;
  EXPECT_EQ(formatDuration(65.0), "1m05s");
  EXPECT_EQ(formatDuration(45.0), "45s");
  EXPECT_EQ(formatDuration(0.4), "0s");
  EXPECT_EQ(formatDuration(600.0), "10m00s");
}

TEST(ProgressFormat, HoursEta) {
  // 62 s for 1 of 61 chunks: 60 more take 3720 s = 1 h 2 min.
  const std::string line = formatProgress(Progress{"voxelize", 1, 61}, 62.0, 62.0);
  EXPECT_TRUE(contains(line, "ETA 1h02m")) << line;
  EXPECT_EQ(formatDuration(3720.0), "1h02m");
  EXPECT_EQ(formatDuration(3600.0), "1h00m");
}

TEST(ProgressFormat, NoEtaWithoutProgressOrTime) {
  EXPECT_FALSE(contains(formatProgress(Progress{"voxelize", 0, 10}, 10.0, 10.0), "ETA"));
  EXPECT_FALSE(contains(formatProgress(Progress{"voxelize", 5, 10}, 0.5, 10.0), "ETA"));
  EXPECT_FALSE(contains(formatProgress(Progress{"voxelize", 10, 10}, 10.0, 10.0), "ETA"));
}

TEST(ProgressFormat, NoRateWithoutVoxels) {
  const std::string line = formatProgress(Progress{"voxelize", 5, 10}, 10.0, 10.0);
  EXPECT_FALSE(contains(line, "voxels/s")) << line;
  Progress p{"voxelize", 5, 10};
  p.voxels = 100;
  EXPECT_FALSE(contains(formatProgress(p, 0.0, 0.0), "voxels/s"));
}

TEST(ProgressFormat, OtherPhaseHasNoChunkWord) {
  const std::string line = formatProgress(Progress{"merge", 3, 7}, 2.0, 30.0);
  EXPECT_FALSE(contains(line, "chunk")) << line;
  EXPECT_TRUE(contains(line, "merge      [")) << line;
  EXPECT_TRUE(contains(line, " 3/7  ")) << line;
  EXPECT_TRUE(contains(line, "  30.0s")) << line;
}

TEST(ProgressFormat, UnknownTotal) {
  EXPECT_EQ(formatProgress(Progress{"write", 0, 0}, 0.0, 3.4), "write      0  3.4s");
  EXPECT_EQ(formatProgress(Progress{"read", 12, 0}, 1.0, 3.45), "read       12  3.5s");
  Progress p{"read", 12, 0};
  p.voxels = 2'000;
  EXPECT_EQ(formatProgress(p, 2.0, 5.0), "read       12  1.0 K voxels/s  5.0s");
}

TEST(ProgressFormat, DoneBeyondTotalClamps) {
  const std::string line = formatProgress(Progress{"merge", 12, 10}, 2.0, 2.0);
  EXPECT_TRUE(contains(line, "[##############################] 100.0%")) << line;
}

}  // namespace
}  // namespace lsvdag::app
