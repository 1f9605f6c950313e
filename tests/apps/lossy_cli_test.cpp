// lsvdag-convert --lossy run as a program, and lsvdag-info's record of it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "lsvdag/diff.h"
#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "lsvdag/lossy.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kInfo = LSVDAG_INFO_EXE;
const std::string kValidate = LSVDAG_VALIDATE_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

Dag load(const std::string& path) {
  Result<FileContents> file = readFile(path);
  EXPECT_TRUE(file.isOk()) << file.status().toString();
  return file.isOk() ? std::move(file->dag) : Dag{};
}

class LossyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    lossless_ = dir_.file("knot.lsvdag");
    AppRun r = runApp(kConvert, {kSample, lossless_, "--levels", "8", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  TempDir dir_;
  std::string lossless_;
};

TEST_F(LossyCli, RecordsTheExactErrorAndTheOptions) {
  const std::string out = dir_.file("lossy.lsvdag");
  const std::string stats = dir_.file("stats.json");
  AppRun r = runApp(kConvert, {lossless_, out, "--lossy", "--stats-json", stats});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "lossy pass: ")) << r.out;

  AppRun valid = runApp(kValidate, {"--full", out});
  EXPECT_EQ(valid.exitCode, 0) << valid.out << valid.err;

  const Dag before = load(lossless_), after = load(out);
  auto diff = diffVoxels(before, after);
  ASSERT_TRUE(diff.isOk());
  ASSERT_GT(diff->differing, 0u) << "the sample should lose some voxels at L=8";
  EXPECT_LT(dagSizes(after).paperBytes, dagSizes(before).paperBytes);

  // The library gives the same scene.
  auto lib = compressLossy(before, LossyOptions{});
  ASSERT_TRUE(lib.isOk());
  EXPECT_TRUE(identicalDags(lib->dag, after));

  Result<FileContents> file = readFile(out);
  ASSERT_TRUE(file.isOk());
  const Metadata& meta = file->info.metadata;
  EXPECT_EQ(meta.at(kMetaLossyVoxelsChanged), std::to_string(diff->differing));
  EXPECT_EQ(meta.at(kMetaLossyVoxelsInput), std::to_string(diff->voxelsA));
  EXPECT_EQ(std::strtod(meta.at(kMetaError).c_str(), nullptr), diff->error());
  EXPECT_EQ(meta.at(kMetaLossyMethod), "rate-distortion");
  EXPECT_EQ(meta.at(kMetaLossyDiffFactor), "2");
  EXPECT_EQ(meta.at(kMetaLossyMaxRefCount), "16");
  EXPECT_EQ(meta.at(kMetaLossyLooseTopology), "1");
  EXPECT_EQ(meta.at(kMetaLossyMinGain), "2.5");
  EXPECT_EQ(meta.at(kMetaLossyGain), "2.5");
  for (const char* key : {kMetaLossyInflation, kMetaLossyStrict, kMetaLossyMaxError,
                          kMetaLossyMaxBytes, kMetaLossyBytesEncoding})
    EXPECT_EQ(meta.count(key), 0u) << key;
  EXPECT_TRUE(has(meta.at(kMetaOptions), "lossy=rd,p:2,R:16,loose:1,min-gain:2.5"))
      << meta.at(kMetaOptions);

  AppRun info = runApp(kInfo, {"--json", out});
  ASSERT_EQ(info.exitCode, 0) << info.err;
  EXPECT_TRUE(has(info.out, "\"lossy\": {\"error\": ")) << info.out;
  EXPECT_TRUE(has(info.out, "\"method\": \"rate-distortion\"")) << info.out;
  EXPECT_TRUE(has(info.out, "\"voxels_changed\": " + std::to_string(diff->differing)));
  EXPECT_TRUE(has(info.out, "\"diff_factor\": 2"));
  EXPECT_TRUE(has(info.out, "\"min_gain\": 2.5"));
  EXPECT_TRUE(has(info.out, "\"loose_topology\": 1"));
  EXPECT_FALSE(has(info.out, "\"strict\"")) << info.out;
  AppRun text = runApp(kInfo, {out});
  EXPECT_TRUE(has(text.out, "exact error")) << text.out;
  EXPECT_TRUE(has(text.out, "rate-distortion method")) << text.out;
  // A lossless file has no lossy record.
  AppRun plain = runApp(kInfo, {"--json", lossless_});
  EXPECT_FALSE(has(plain.out, "\"lossy\"")) << plain.out;

  const std::string json = readBytes(stats);
  for (const char* key : {"\"lossy\": {", "\"heights\": [", "\"candidates\": ",
                          "\"similarity_seconds\": ", "\"gain\": 2.5", "\"selections\": 1"})
    EXPECT_TRUE(has(json, key)) << key << " missing in " << json;
}

TEST_F(LossyCli, ThePapersMethodRecordsWhatItAlwaysDid) {
  const std::string out = dir_.file("paper.lsvdag");
  const std::string stats = dir_.file("stats.json");
  AppRun r = runApp(kConvert,
                    {lossless_, out, "--lossy", "--method", "paper", "--stats-json", stats, "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Dag before = load(lossless_), after = load(out);
  LossyOptions o;
  o.method = LossyMethod::kPaper;
  auto lib = compressLossy(before, o);
  ASSERT_TRUE(lib.isOk());
  EXPECT_TRUE(identicalDags(lib->dag, after));
  auto diff = diffVoxels(before, after);
  ASSERT_TRUE(diff.isOk());
  ASSERT_GT(diff->differing, 0u);

  Result<FileContents> file = readFile(out);
  ASSERT_TRUE(file.isOk());
  const Metadata& meta = file->info.metadata;
  EXPECT_EQ(meta.at(kMetaLossyVoxelsChanged), std::to_string(diff->differing));
  EXPECT_EQ(meta.at(kMetaLossyDiffFactor), "1");
  EXPECT_EQ(meta.at(kMetaLossyInflation), "2");
  EXPECT_EQ(meta.at(kMetaLossyMaxRefCount), "1");
  EXPECT_EQ(meta.at(kMetaLossyStrict), "false");
  for (const char* key : {kMetaLossyMethod, kMetaLossyMaxError, kMetaLossyGain, kMetaLossyMinGain,
                          kMetaLossyLooseTopology})
    EXPECT_EQ(meta.count(key), 0u) << key;
  EXPECT_TRUE(has(meta.at(kMetaOptions), "lossy=p:1,r:2,R:1")) << meta.at(kMetaOptions);
  AppRun info = runApp(kInfo, {"--json", out});
  EXPECT_TRUE(has(info.out, "\"method\": \"paper\"")) << info.out;
  EXPECT_TRUE(has(info.out, "\"strict\": false")) << info.out;
  const std::string json = readBytes(stats);
  for (const char* key : {"\"islands\": ", "\"clusters\": "})
    EXPECT_TRUE(has(json, key)) << key << " missing in " << json;
  EXPECT_FALSE(has(json, "\"gain\"")) << json;
}

TEST_F(LossyCli, OptionsReachThePass) {
  const std::string out = dir_.file("p.lsvdag");
  AppRun r = runApp(kConvert, {lossless_, out, "--lossy", "--method", "paper", "--diff-factor",
                               "2.5", "--inflation", "3", "--max-refcount", "4", "--strict", "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  LossyOptions o;
  o.method = LossyMethod::kPaper;
  o.diffFactor = 2.5;
  o.inflation = 3;
  o.maxRefCount = 4;
  o.strict = true;
  auto lib = compressLossy(load(lossless_), o);
  ASSERT_TRUE(lib.isOk());
  EXPECT_TRUE(identicalDags(lib->dag, load(out)));
  Result<FileContents> file = readFile(out);
  ASSERT_TRUE(file.isOk());
  EXPECT_EQ(file->info.metadata.at(kMetaLossyStrict), "true");
  EXPECT_EQ(file->info.metadata.at(kMetaLossyDiffFactor), "2.5");
  EXPECT_EQ(file->info.metadata.at(kMetaLossyMaxRefCount), "4");

  // The rate-distortion method's own options.
  const std::string rd = dir_.file("rd.lsvdag");
  r = runApp(kConvert, {lossless_, rd, "--lossy", "--diff-factor", "3", "--max-refcount", "2",
                        "--loose-topology", "2", "--min-gain", "1.5", "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  LossyOptions q;
  q.diffFactor = 3;
  q.maxRefCount = 2;
  q.looseTopology = 2;
  q.minGain = 1.5;
  auto rdLib = compressLossy(load(lossless_), q);
  ASSERT_TRUE(rdLib.isOk());
  EXPECT_TRUE(identicalDags(rdLib->dag, load(rd)));
  file = readFile(rd);
  ASSERT_TRUE(file.isOk());
  EXPECT_EQ(file->info.metadata.at(kMetaLossyLooseTopology), "2");
  EXPECT_EQ(file->info.metadata.at(kMetaLossyMinGain), "1.5");
  EXPECT_EQ(file->info.metadata.at(kMetaLossyMaxRefCount), "2");
}

TEST_F(LossyCli, ByteBudgetIsKeptInTheOutputEncoding) {
  const Dag before = load(lossless_);
  const uint64_t full = encodedBytes(before, NodeEncoding::kCompact).value();
  for (const uint64_t budget : {full * 9 / 10, full * 4 / 5}) {
    const std::string out = dir_.file("bytes" + std::to_string(budget) + ".lsvdag");
    AppRun r = runApp(kConvert, {lossless_, out, "--lossy", "--max-bytes", std::to_string(budget),
                                 "--encoding", "compact", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Dag after = load(out);
    const uint64_t bytes = encodedBytes(after, NodeEncoding::kCompact).value();
    EXPECT_LE(bytes, budget);
    EXPECT_GE(bytes, budget * 99 / 100) << "more error than the budget needs";
    Result<FileContents> file = readFile(out);
    ASSERT_TRUE(file.isOk());
    EXPECT_EQ(file->info.metadata.at(kMetaLossyMaxBytes), std::to_string(budget));
    EXPECT_EQ(file->info.metadata.at(kMetaLossyBytesEncoding), "compact");
    auto diff = diffVoxels(before, after);
    ASSERT_TRUE(diff.isOk());
    EXPECT_EQ(file->info.metadata.at(kMetaLossyVoxelsChanged), std::to_string(diff->differing));
  }
  // Sizes with suffixes, and .svdag output counts svdag bytes.
  const std::string svdag = dir_.file("budget.svdag");
  const uint64_t plain = encodedBytes(before, NodeEncoding::kSvdag).value();
  AppRun r = runApp(kConvert, {lossless_, svdag, "--lossy", "--max-bytes",
                               std::to_string(plain * 85 / 100 / 1024) + "K", "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // Other outputs have no encoding to count in: a usage error, and no file.
  const std::string vdb = dir_.file("budget.vdb");
  r = runApp(kConvert, {lossless_, vdb, "--lossy", "--max-bytes", "1M", "-q"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, "--max-bytes applies to .lsvdag and .svdag output only")) << r.err;
  EXPECT_FALSE(fileExists(vdb));
  // A budget no merge reaches: a clear error and no file.
  const std::string none = dir_.file("none.lsvdag");
  r = runApp(kConvert, {lossless_, none, "--lossy", "--max-bytes", "1K", "-q"});
  EXPECT_NE(r.exitCode, 0);
  EXPECT_TRUE(has(r.err, "cannot be reached")) << r.err;
  EXPECT_FALSE(fileExists(none));
}

// --transforms auto merges up to a symmetry where the output stores
// symmetries; the choice is recorded, and `none` writes what it always did.
TEST_F(LossyCli, TransformsFollowTheOutputEncoding) {
  struct Case {
    std::string name;
    std::vector<std::string> args;
    const char* recorded;  // lossy.transforms, or nullptr for none
  } cases[] = {
      {"svdag.lsvdag", {}, nullptr},
      {"symmetric.lsvdag", {"--encoding", "symmetric"}, "all"},
      {"symmetric-cross.lsvdag", {"--encoding", "symmetric-cross"}, "all"},
      {"none.lsvdag", {"--encoding", "symmetric-cross", "--transforms", "none"}, nullptr},
      {"reflections.lsvdag",
       {"--encoding", "compact", "--transforms", "reflections"},
       "reflections"},
      {"paper.lsvdag", {"--encoding", "symmetric", "--method", "paper"}, nullptr},
      {"paper-none.lsvdag", {"--method", "paper", "--transforms", "none"}, nullptr},
  };
  const Dag before = load(lossless_);
  for (const Case& c : cases) {
    const std::string out = dir_.file(c.name);
    std::vector<std::string> args = {lossless_, out, "--lossy", "--max-error", "1%", "-q"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    AppRun r = runApp(kConvert, args);
    ASSERT_EQ(r.exitCode, 0) << c.name << r.err;
    Result<FileContents> file = readFile(out);
    ASSERT_TRUE(file.isOk());
    const Metadata& meta = file->info.metadata;
    const auto it = meta.find(kMetaLossyTransforms);
    if (c.recorded) {
      ASSERT_NE(it, meta.end()) << c.name;
      EXPECT_EQ(it->second, c.recorded) << c.name;
      EXPECT_TRUE(has(meta.at(kMetaOptions), std::string("transforms:") + c.recorded));
      AppRun info = runApp(kInfo, {"--json", out});
      EXPECT_TRUE(has(info.out, std::string("\"transforms\": \"") + c.recorded + "\"")) << info.out;
    } else {
      EXPECT_EQ(it, meta.end()) << c.name;
    }
    auto diff = diffVoxels(before, file->dag);
    ASSERT_TRUE(diff.isOk());
    EXPECT_LE(diff->error(), 0.01) << c.name;
    EXPECT_EQ(meta.at(kMetaLossyVoxelsChanged), std::to_string(diff->differing)) << c.name;
  }
  // In the symmetric encodings merges up to a symmetry take fewer bytes.
  const uint64_t all =
      encodedBytes(load(dir_.file("symmetric-cross.lsvdag")), NodeEncoding::kSymmetricCross)
          .value();
  const uint64_t none =
      encodedBytes(load(dir_.file("none.lsvdag")), NodeEncoding::kSymmetricCross).value();
  EXPECT_LT(all, none);
}

TEST_F(LossyCli, ErrorBudgetIsKeptAndAcceptsPercentages) {
  const Dag before = load(lossless_);
  for (const char* budget : {"0.002", "0.2%", "0"}) {
    const std::string out = dir_.file(std::string("b") + budget + ".lsvdag");
    AppRun r = runApp(
        kConvert, {lossless_, out, "--lossy", "--diff-factor", "3", "--max-error", budget, "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto diff = diffVoxels(before, load(out));
    ASSERT_TRUE(diff.isOk());
    EXPECT_LE(diff->error(), 0.002) << budget;
    Result<FileContents> file = readFile(out);
    ASSERT_TRUE(file.isOk());
    EXPECT_EQ(std::strtod(file->info.metadata.at(kMetaLossyMaxError).c_str(), nullptr),
              std::string(budget) == "0" ? 0.0 : 0.002);
  }
  EXPECT_EQ(readBytes(dir_.file("b0.002.lsvdag")), readBytes(dir_.file("b0.2%.lsvdag")));
  EXPECT_TRUE(identicalDags(load(dir_.file("b0.lsvdag")), before));
}

TEST_F(LossyCli, SameBytesForAnyThreadCountAndFromTheMesh) {
  const std::string one = dir_.file("one.lsvdag"), two = dir_.file("two.lsvdag");
  const std::string mesh = dir_.file("mesh.lsvdag");
  ASSERT_EQ(runApp(kConvert, {lossless_, one, "--lossy", "-j", "1", "-q"}).exitCode, 0);
  ASSERT_EQ(runApp(kConvert, {lossless_, two, "--lossy", "-j", "2", "-q"}).exitCode, 0);
  EXPECT_EQ(readBytes(one), readBytes(two));
  // Straight from the mesh: the same scene (the metadata names another source).
  ASSERT_EQ(runApp(kConvert, {kSample, mesh, "--levels", "8", "--lossy", "-q"}).exitCode, 0);
  EXPECT_TRUE(identicalDags(load(one), load(mesh)));
}

TEST_F(LossyCli, BadLossyOptionsAreUsageErrors) {
  const std::string out = dir_.file("bad.lsvdag");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  } cases[] = {
      {{"--diff-factor", "2"}, "--diff-factor applies with --lossy only"},
      {{"--max-error", "0.01"}, "--max-error applies with --lossy only"},
      {{"--strict"}, "--strict applies with --lossy only"},
      {{"--lossy", "--method", "paper", "--inflation", "1"}, "--inflation must be a number > 1"},
      {{"--lossy", "--method", "paper", "--inflation", "nan"}, "--inflation"},
      {{"--lossy", "--diff-factor", "-1"}, "--diff-factor"},
      {{"--lossy", "--max-refcount", "0"}, "--max-refcount"},
      {{"--lossy", "--max-error", "-0.1"}, "is not a fraction"},
      {{"--lossy", "--max-error", "abc"}, "is not a fraction"},
      {{"--lossy", "--max-error", "1%%"}, "is not a fraction"},
      {{"--lossy", "--max-error", ""}, "is not a fraction"},
      {{"--min-gain", "2"}, "--min-gain applies with --lossy only"},
      {{"--max-bytes", "1M"}, "--max-bytes applies with --lossy only"},
      {{"--lossy", "--method", "mcl"}, "--method"},
      {{"--lossy", "--inflation", "3"}, "--inflation applies with --method paper only"},
      {{"--lossy", "--strict"}, "--strict applies with --method paper only"},
      {{"--lossy", "--method", "paper", "--min-gain", "2"}, "--min-gain applies with --method rd"},
      {{"--lossy", "--method", "paper", "--max-bytes", "1M"},
       "--max-bytes applies with --method rd"},
      {{"--lossy", "--min-gain", "0"}, "--min-gain must be a number > 0"},
      {{"--lossy", "--min-gain", "-1"}, "--min-gain must be a number > 0"},
      {{"--lossy", "--loose-topology", "3"}, "--loose-topology"},
      {{"--lossy", "--max-bytes", "1M", "--max-error", "1%"}, "not both"},
      {{"--lossy", "--max-bytes", "abc"}, "is not a size"},
      {{"--lossy", "--max-bytes", "0"}, "is not a size"},
      {{"--transforms", "all"}, "--transforms applies with --lossy only"},
      {{"--lossy", "--method", "paper", "--transforms", "all"},
       "--transforms all applies with --method rd"},
      {{"--lossy", "--method", "paper", "--transforms", "reflections"},
       "--transforms reflections applies with --method rd"},
      {{"--lossy", "--transforms", "some"}, "--transforms"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {lossless_, out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    AppRun r = runApp(kConvert, args);
    EXPECT_EQ(r.exitCode, 2) << c.message;
    EXPECT_TRUE(has(r.err, c.message)) << c.message << " -- stderr: " << r.err;
    EXPECT_FALSE(fileExists(out));
  }
}

TEST_F(LossyCli, HelpDescribesTheLossyOptions) {
  AppRun help = runApp(kConvert, {"--help"});
  EXPECT_EQ(help.exitCode, 0);
  for (const char* flag :
       {"--lossy", "--method", "--diff-factor", "--inflation", "--max-refcount", "--strict",
        "--max-error", "--max-bytes", "--min-gain", "--loose-topology", "--transforms"})
    EXPECT_TRUE(has(help.out, flag)) << flag;
  // The defaults it names are the library's.
  const std::string p =
      "(default " + std::to_string(static_cast<int>(effectiveDiffFactor({}))) + " for rd";
  const std::string r = "(default " + std::to_string(effectiveMaxRefCount({})) + " for rd";
  EXPECT_TRUE(has(help.out, p)) << help.out;
  EXPECT_TRUE(has(help.out, r)) << help.out;
}

}  // namespace
}  // namespace lsvdag::testing
