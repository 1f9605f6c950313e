// lsvdag-diff run as a program.
#include <gtest/gtest.h>

#include <string>

#include "lsvdag/format.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kDiff = LSVDAG_DIFF_EXE;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string writeScene(const TempDir& dir, const std::string& name, int levels,
                       const std::vector<Voxel>& v) {
  const std::string path = dir.file(name);
  EXPECT_TRUE(writeFile(path, buildFromVoxels(levels, v), {}).isOk());
  return path;
}

TEST(DiffCli, ReportsExactCountsAsTextAndJson) {
  TempDir dir;
  const std::string a =
      writeScene(dir, "a.lsvdag", 5, {{0, 0, 0}, {1, 2, 3}, {9, 9, 9}, {31, 0, 31}});
  const std::string b = writeScene(dir, "b.lsvdag", 5, {{0, 0, 0}, {1, 2, 3}, {9, 9, 8}});
  AppRun r = runApp(kDiff, {a, b, "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"voxels_a\": 4")) << r.out;
  EXPECT_TRUE(has(r.out, "\"voxels_b\": 3")) << r.out;
  EXPECT_TRUE(has(r.out, "\"differing\": 3")) << r.out;
  EXPECT_TRUE(has(r.out, "\"error\": 0.75")) << r.out;
  r = runApp(kDiff, {a, b});
  ASSERT_EQ(r.exitCode, 0);
  EXPECT_TRUE(has(r.out, "differing    3")) << r.out;
  EXPECT_TRUE(has(r.out, "75.000000%")) << r.out;
}

TEST(DiffCli, ErrorsAndUsage) {
  TempDir dir;
  const std::string a = writeScene(dir, "a.lsvdag", 5, {{0, 0, 0}});
  const std::string c = writeScene(dir, "c.lsvdag", 6, {{0, 0, 0}});
  AppRun r = runApp(kDiff, {a, c});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "different levels (5 and 6)")) << r.err;
  r = runApp(kDiff, {a, dir.file("missing.lsvdag")});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "missing.lsvdag")) << r.err;
  EXPECT_EQ(runApp(kDiff, {a}).exitCode, 2);
  EXPECT_EQ(runApp(kDiff, {a, a, "--bogus"}).exitCode, 2);
  r = runApp(kDiff, {"--help"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(has(r.out, "--json"));
}

}  // namespace
}  // namespace lsvdag::testing
