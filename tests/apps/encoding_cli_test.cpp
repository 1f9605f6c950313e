// The node encodings through the apps: lsvdag-convert --encoding (with
// --lossy and --zstd), lsvdag-info's encoding and bytes_by_encoding,
// lsvdag-validate, lsvdag-diff and lsvdag-render on every encoding, and back
// to svdag byte for byte.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>
#include <vector>

#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kInfo = LSVDAG_INFO_EXE;
const std::string kValidate = LSVDAG_VALIDATE_EXE;
const std::string kDiff = LSVDAG_DIFF_EXE;
const std::string kRender = LSVDAG_RENDER_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(EncodingCli, EveryEncodingConvertsValidatesRendersAndComesBackIdentical) {
  TempDir dir;
  ::mkdir(dir.file("a").c_str(), 0755);
  ::mkdir(dir.file("b").c_str(), 0755);
  // The svdag file and the others under the same name, so their metadata
  // (the source file name) is the same when converted back.
  const std::string svdag = dir.file("a/knot.lsvdag");
  ASSERT_EQ(runApp(kConvert, {kSample, svdag, "--levels", "7", "-q"}).exitCode, 0);
  auto reference = readFile(svdag);
  ASSERT_TRUE(reference);
  for (const char* enc : {"compact", "symmetric", "compact-cross", "symmetric-cross"}) {
    SCOPED_TRACE(enc);
    const bool cross = std::string(enc).find("-cross") != std::string::npos;
    for (bool zstd : {false, true}) {
      const std::string out = dir.file("b/knot.lsvdag");
      std::vector<std::string> args = {svdag, out, "--encoding", enc, "-q", "-f"};
      if (zstd) args.push_back("--zstd");
      AppRun r = runApp(kConvert, args);
      ASSERT_EQ(r.exitCode, 0) << r.err;
      auto file = readFile(out);
      ASSERT_TRUE(file) << file.status().toString();
      EXPECT_EQ(encodingName(file->info.encoding), std::string(enc));
      EXPECT_TRUE(identicalDags(file->dag, reference->dag));
      r = runApp(kValidate, {out});
      EXPECT_EQ(r.exitCode, 0) << r.err;
      EXPECT_TRUE(has(r.out, cross ? "format 1.2" : "format 1.1")) << r.out;
      r = runApp(kInfo, {"--json", out});
      ASSERT_EQ(r.exitCode, 0) << r.err;
      EXPECT_TRUE(has(r.out, std::string("\"encoding\": \"") + enc + "\"")) << r.out;
      for (NodeEncoding e : kNodeEncodings) {
        auto bytes = encodedBytes(reference->dag, e);
        ASSERT_TRUE(bytes);
        EXPECT_TRUE(
            has(r.out, std::string("\"") + encodingName(e) + "\": " + std::to_string(*bytes)))
            << encodingName(e) << " in " << r.out;
      }
      auto symmetryAlone = symmetryAloneBytes(reference->dag);
      auto crossAlone = crossLevelAloneBytes(reference->dag);
      ASSERT_TRUE(symmetryAlone && crossAlone);
      EXPECT_TRUE(has(r.out, "\"bytes_symmetry_alone\": " + std::to_string(*symmetryAlone)));
      EXPECT_TRUE(has(r.out, "\"bytes_cross_level_alone\": " + std::to_string(*crossAlone)));
      r = runApp(kDiff, {svdag, out});
      EXPECT_EQ(r.exitCode, 0) << r.err;
      EXPECT_TRUE(has(r.out, "differing    0")) << r.out;
      const std::string pngA = dir.file("a.png"), pngB = dir.file("b.png");
      ASSERT_EQ(runApp(kRender, {"-q", "-f", "--width", "48", "--height", "32", "-o", pngA, svdag})
                    .exitCode,
                0);
      ASSERT_EQ(runApp(kRender, {"-q", "-f", "--width", "48", "--height", "32", "-o", pngB, out})
                    .exitCode,
                0);
      EXPECT_EQ(readBytes(pngA), readBytes(pngB));
      // Back to svdag: the same bytes as converting the svdag file itself.
      const std::string back = dir.file("back.lsvdag"), direct = dir.file("direct.lsvdag");
      ASSERT_EQ(runApp(kConvert, {out, back, "-q", "-f"}).exitCode, 0);
      ASSERT_EQ(runApp(kConvert, {svdag, direct, "-q", "-f"}).exitCode, 0);
      EXPECT_EQ(readBytes(back), readBytes(direct));
    }
  }
}

// The pass's merges do not depend on the encoding, given the same choice of
// transforms (auto merges up to a symmetry for the symmetric encodings).
TEST(EncodingCli, LossyComposesWithTheEncodings) {
  TempDir dir;
  const std::string a = dir.file("lossy-svdag.lsvdag"), b = dir.file("lossy-sym.lsvdag");
  const std::string c = dir.file("lossy-compact-all.lsvdag"), d = dir.file("lossy-sym-auto.lsvdag");
  auto convert = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {kSample, out, "--levels", "7", "--lossy", "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    ASSERT_EQ(runApp(kConvert, args).exitCode, 0) << out;
  };
  convert(a, {});
  convert(b, {"--encoding", "symmetric", "--transforms", "none"});
  convert(c, {"--encoding", "compact", "--transforms", "all"});
  convert(d, {"--encoding", "symmetric"});
  auto fa = readFile(a), fb = readFile(b), fc = readFile(c), fd = readFile(d);
  ASSERT_TRUE(fa && fb && fc && fd);
  EXPECT_TRUE(identicalDags(fa->dag, fb->dag));
  EXPECT_EQ(fa->info.metadata.at(kMetaError), fb->info.metadata.at(kMetaError));
  EXPECT_TRUE(identicalDags(fc->dag, fd->dag));
  EXPECT_EQ(fc->info.metadata.at(kMetaError), fd->info.metadata.at(kMetaError));
  EXPECT_FALSE(identicalDags(fa->dag, fd->dag));
}

TEST(EncodingCli, BadEncodingOptionsAreUsageErrorsAndWriteNothing) {
  TempDir dir;
  const std::string out = dir.file("x.lsvdag");
  AppRun r = runApp(kConvert, {kSample, out, "--levels", "5", "--encoding", "ssvdag"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, "--encoding")) << r.err;
  EXPECT_FALSE(fileExists(out));
  const std::string vdb = dir.file("x.vdb");
  r = runApp(kConvert, {kSample, vdb, "--levels", "5", "--encoding", "compact"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, "--encoding applies to .lsvdag output only")) << r.err;
  EXPECT_FALSE(fileExists(vdb));
  r = runApp(kConvert, {"--help"});
  EXPECT_TRUE(has(r.out, "--encoding")) << r.out;
  EXPECT_TRUE(has(r.out, "symmetric")) << r.out;
}

}  // namespace
}  // namespace lsvdag::testing
