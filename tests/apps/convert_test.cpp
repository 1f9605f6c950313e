// lsvdag-convert run as a program: exit codes, messages, outputs, determinism.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "lsvdag/build.h"
#include "lsvdag/format.h"
#include "lsvdag/io/mesh_io.h"
#include "lsvdag/io/paper_compact_io.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;
const std::string kGolden = LSVDAG_GOLDEN_FILE;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// A small OBJ: a tetrahedron inside [0,1]^3.
const char* kTetra =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "f 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";

TEST(ConvertCli, HelpAndVersionExitZero) {
  AppRun help = runApp(kConvert, {"--help"});
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_TRUE(has(help.out, "--levels"));
  EXPECT_TRUE(has(help.out, "--bbox"));
  AppRun version = runApp(kConvert, {"--version"});
  EXPECT_EQ(version.exitCode, 0);
  EXPECT_TRUE(has(version.out, "lsvdag-convert 0.1.0"));
  EXPECT_TRUE(has(version.out, "format 1.2"));
}

TEST(ConvertCli, UsageErrorsExitTwoAndWriteNothing) {
  TempDir dir;
  const std::string mesh = dir.write("t.obj", kTetra);
  const std::string out = dir.file("t.lsvdag");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  } cases[] = {
      {{mesh, out}, "--levels is required"},
      {{mesh, out, "--levels", "2"}, "--levels"},
      {{mesh, out, "--levels", "21"}, "--levels"},
      {{mesh, out, "--levels", "x"}, "--levels"},
      {{mesh, out, "--levels", "5", "--frobnicate"}, "frobnicate"},
      {{mesh, dir.file("t.obj"), "--levels", "5"},
       "must end in .lsvdag, .vdb, .nvdb, .svdag, .esvdag or .ssvdag"},
      {{dir.write("t.xyz", "1 2 3\n"), out, "--levels", "5"}, "not a supported"},
      {{mesh, out, "--levels", "5", "--chunk-levels", "6"}, "exceeds --levels"},
      {{mesh, out, "--levels", "5", "--bbox", "0", "0", "0"}, "bbox"},
      {{mesh}, "output is required"},
      {{mesh, dir.file("t.vdb")}, "--levels is required for mesh input"},
      {{mesh, out, "--levels", "5", "--grid", "g"}, "apply to .vdb input only"},
      {{mesh, out, "--levels", "5", "--vdb-voxels", "surface"}, "apply to .vdb input only"},
      {{mesh, out, "--levels", "5", "--vdb-voxels", "bogus"}, "--vdb-voxels"},
      {{mesh, out, "--levels", "5", "--vdb-type", "bool"},
       "--vdb-type applies to .vdb output only"},
      {{mesh, dir.file("t.svdag"), "--levels", "5", "--zstd"},
       "--zstd applies to .lsvdag output only"},
      {{kGolden, out, "--levels", "5"}, "has its own levels"},
      {{kGolden, out, "--bbox", "0", "0", "0", "1", "1", "1"}, "--bbox applies to mesh input only"},
  };
  for (const Case& c : cases) {
    AppRun r = runApp(kConvert, c.args);
    EXPECT_EQ(r.exitCode, 2) << c.message;
    EXPECT_TRUE(has(r.err, c.message)) << "stderr: " << r.err;
    EXPECT_FALSE(fileExists(out));
  }
}

// The output (or --stats-json) naming the input, by its path or through a
// link, is refused before any work, and the input keeps its bytes.
TEST(ConvertCli, NeverWritesOverItsInput) {
  TempDir dir;
  const std::string in = dir.file("in.lsvdag");
  ASSERT_EQ(runApp(kConvert, {kSample, in, "--levels", "6", "-q"}).exitCode, 0);
  const std::string before = readBytes(in);
  const std::string link = dir.file("link.lsvdag");
  ASSERT_EQ(symlink(in.c_str(), link.c_str()), 0);
  const std::string out = dir.file("out.lsvdag");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  } cases[] = {
      {{in, in, "--lossy"}, "is the input file"},
      {{in, dir.path() + "/./in.lsvdag"}, "is the input file"},
      {{in, link, "--lossy"}, "is the input file"},
      {{link, in}, "is the input file"},
      {{in, out, "--stats-json", in}, "--stats-json '" + in + "' is the input file"},
      {{in, out, "--stats-json", out}, "is the output file"},
  };
  for (const Case& c : cases) {
    AppRun r = runApp(kConvert, c.args);
    EXPECT_EQ(r.exitCode, 2) << c.message;
    EXPECT_TRUE(has(r.err, c.message)) << "stderr: " << r.err;
    EXPECT_TRUE(readBytes(in) == before) << c.message;
    EXPECT_FALSE(fileExists(out)) << c.message;
  }
  // Another path still works, and the input is still the input.
  EXPECT_EQ(runApp(kConvert, {link, out, "-q"}).exitCode, 0);
  EXPECT_TRUE(fileExists(out));
  EXPECT_TRUE(readBytes(in) == before);
}

// A folder that is missing or read-only, for the output or --stats-json, is
// an error (exit 1) that names it before any work: no output, no stats.
TEST(ConvertCli, ChecksTheOutputFoldersFirst) {
  TempDir dir;
  const std::string locked = dir.file("locked");
  ASSERT_EQ(mkdir(locked.c_str(), 0500), 0);
  const std::string out = dir.file("out.lsvdag"), stats = dir.file("stats.json");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  } cases[] = {
      {{kSample, dir.file("missing/out.lsvdag"), "--levels", "6"},
       "folder '" + dir.file("missing") + "' does not exist"},
      {{kSample, out, "--levels", "6", "--stats-json", dir.file("missing/s.json")},
       "--stats-json '" + dir.file("missing/s.json") + "'"},
      {{kSample, out, "--levels", "6", "--stats-json", stats, "--lossy", "--max-error", "1%",
        "--encoding", "symmetric"},
       ""},
  };
  const bool root = geteuid() == 0;  // root writes into read-only folders
  for (const Case& c : cases) {
    AppRun r = runApp(kConvert, c.args);
    if (c.message.empty()) {
      EXPECT_EQ(r.exitCode, 0) << r.err;
      continue;
    }
    EXPECT_EQ(r.exitCode, 1) << c.message;
    EXPECT_TRUE(has(r.err, c.message)) << "stderr: " << r.err;
    EXPECT_FALSE(fileExists(out)) << c.message;
    EXPECT_FALSE(fileExists(stats)) << c.message;
  }
  if (!root) {
    AppRun r = runApp(kConvert, {kSample, locked + "/out.lsvdag", "--levels", "6"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(has(r.err, "is not writable")) << r.err;
  }
}

// --stats-json that cannot be written (here: a folder) fails the run, and
// the output is not left behind without it.
TEST(ConvertCli, AllOutputsOrNone) {
  TempDir dir;
  const std::string out = dir.file("out.lsvdag"), folder = dir.file("stats");
  ASSERT_EQ(mkdir(folder.c_str(), 0700), 0);
  AppRun r = runApp(kConvert, {kSample, out, "--levels", "6", "--stats-json", folder, "-q", "-f"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, folder)) << r.err;
  EXPECT_TRUE(has(r.err, "was not kept either")) << r.err;
  EXPECT_FALSE(fileExists(out));
}

TEST(ConvertCli, ConvertsTheSampleMeshLikeTheLibrary) {
  TempDir dir;
  const std::string out = dir.file("knot.lsvdag");
  const std::string stats = dir.file("stats.json");
  AppRun r = runApp(kConvert, {kSample, out, "--levels", "6", "--stats-json", stats});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "11756 voxels"));
  // The summary gives the size of the file written, in its own format.
  EXPECT_TRUE(has(r.out, ": " + std::to_string(readBytes(out).size()) + " bytes written")) << r.out;
  const std::string svdag = dir.file("knot.svdag");
  AppRun sv = runApp(kConvert, {kSample, svdag, "--levels", "6"});
  ASSERT_EQ(sv.exitCode, 0) << sv.err;
  EXPECT_TRUE(has(sv.out, ": " + std::to_string(readBytes(svdag).size()) + " bytes written"))
      << sv.out;
  EXPECT_TRUE(r.err.empty()) << "no progress bar when stderr is not a terminal: " << r.err;

  Result<ValidationReport> valid = validateFile(out, ValidationMode::kFull);
  ASSERT_TRUE(valid.isOk()) << valid.status().toString();
  Result<FileContents> file = readFile(out);
  ASSERT_TRUE(file.isOk()) << file.status().toString();
  EXPECT_EQ(voxelCount(file->dag), 11756u);
  EXPECT_EQ(file->info.metadata.at("source"), "sample-knot.drc");
  EXPECT_TRUE(has(file->info.metadata.at("producer"), "lsvdag-convert"));

  Result<TriangleMesh> mesh = io::readMesh(kSample);
  ASSERT_TRUE(mesh.isOk());
  const Dag expected = buildFromMesh(*mesh, 6, MeshFit{});
  EXPECT_TRUE(identicalDags(expected, file->dag));

  const std::string json = readBytes(stats);
  for (const char* key :
       {"\"voxels\": 11756", "\"levels\": 6", "\"nodes_per_height\": [0, 0, ",
        "\"bytes_svdag\": ", "\"bytes_paper\": ", "\"triangles\": 18432", "\"seconds\": {"}) {
    EXPECT_TRUE(has(json, key)) << key << " missing in " << json;
  }
  const DagSizes sizes = dagSizes(expected);
  EXPECT_TRUE(has(json, "\"bytes_svdag\": " + std::to_string(sizes.svdagBytes())));
  EXPECT_TRUE(has(json, "\"bytes_paper\": " + std::to_string(sizes.paperBytes)));
}

TEST(ConvertCli, StatsJsonIsReplacedAtomically) {
  TempDir dir;
  const std::string out = dir.file("knot.lsvdag");
  const std::string stats = dir.write("stats.json", "old");
  AppRun r = runApp(kConvert, {kSample, out, "--levels", "5", "--stats-json", stats, "-q", "-f"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(readBytes(stats), "\"voxels\": "));
  // No temporary file is left beside it.
  EXPECT_EQ(listDir(dir.path()), (std::vector<std::string>{"knot.lsvdag", "stats.json"}));

  // A directory in the way, or a folder that does not exist: exit 1, the
  // path named, nothing left behind, and no output without its statistics
  // (the first run's output was replaced by the failed run's, then removed).
  ASSERT_EQ(::mkdir(dir.file("taken.json").c_str(), 0755), 0);
  for (const std::string& bad : {dir.file("taken.json"), dir.file("no/such/dir/stats.json")}) {
    SCOPED_TRACE(bad);
    r = runApp(kConvert, {kSample, out, "--levels", "5", "--stats-json", bad, "-q", "-f"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(has(r.err, bad)) << r.err;
    EXPECT_EQ(listDir(dir.path()), (std::vector<std::string>{"stats.json", "taken.json"}));
  }
}

TEST(ConvertCli, QuietPrintsNothing) {
  TempDir dir;
  AppRun r = runApp(kConvert, {kSample, dir.file("q.lsvdag"), "--levels", "5", "--quiet"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(r.out.empty());
  EXPECT_TRUE(r.err.empty());
}

TEST(ConvertCli, FilesAreByteIdenticalForAnyThreadCountAndChunkSize) {
  TempDir dir;
  std::string reference;
  const std::vector<std::vector<std::string>> variants = {{"-j", "1"},
                                                          {"-j", "2"},
                                                          {"-j", "3"},
                                                          {"--chunk-levels", "3"},
                                                          {"--chunk-levels", "5"},
                                                          {"--chunk-levels", "7", "-j", "2"},
                                                          {"--chunk-levels", "8", "-j", "1"}};
  for (size_t i = 0; i < variants.size(); ++i) {
    const std::string out = dir.file("v" + std::to_string(i) + ".lsvdag");
    std::vector<std::string> args = {kSample, out, "--levels", "8", "--quiet"};
    args.insert(args.end(), variants[i].begin(), variants[i].end());
    AppRun r = runApp(kConvert, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string bytes = readBytes(out);
    ASSERT_FALSE(bytes.empty());
    if (i == 0) {
      reference = bytes;
    } else {
      EXPECT_EQ(bytes, reference) << "variant " << i << " differs";
    }
  }
}

TEST(ConvertCli, ExplicitBoxSetsTheTransform) {
  TempDir dir;
  const std::string mesh = dir.write("t.obj", kTetra);
  const std::string out = dir.file("t.lsvdag");
  // A box of longest extent 4 centred on (1, 0.5, 0.5): side 4, origin (-1, -1.5, -1.5).
  AppRun r =
      runApp(kConvert, {mesh, out, "--levels", "4", "--bbox", "-1", "0", "0", "3", "1", "1", "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  Result<FileContents> file = readFile(out);
  ASSERT_TRUE(file.isOk());
  EXPECT_EQ(file->dag.transform.voxelSize, 0.25);
  EXPECT_EQ(file->dag.transform.origin[0], -1.0);
  EXPECT_EQ(file->dag.transform.origin[1], -1.5);
  EXPECT_EQ(file->dag.transform.origin[2], -1.5);
  // The unit tetrahedron spans voxels 4..8 along each axis of the 16^3 grid.
  EXPECT_TRUE(contains(file->dag, 4, 6, 6));
  EXPECT_FALSE(contains(file->dag, 0, 0, 0));
  EXPECT_TRUE(has(file->info.metadata.at("options"), "bbox=-1,0,0,3,1,1"));
}

TEST(ConvertCli, BadInputsFailCleanlyAndLeaveNoFile) {
  TempDir dir;
  struct Case {
    std::string name, content, message;
    std::vector<std::string> extra;
  } cases[] = {
      {"missing.obj", "", "missing.obj", {}},
      {"empty.obj", "", "empty.obj", {}},
      {"nan.obj",
       "v 0 0 0\nv nan 1 0\nv 0 0 1\nf 1 2 3\n",
       "nan.obj:2: vertex 2 has a non-finite coordinate",
       {}},
      {"inf.obj",
       "v 0 0 0\nv 1 inf 0\nv 0 0 1\nf 1 2 3\n",
       "inf.obj:2: vertex 2 has a non-finite coordinate",
       {}},
      {"index.obj", "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 99\n", "99", {}},
      {"nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 0 1\n", "no faces", {}},
      {"point.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n", "zero extent", {}},
      {"garbage.ply", "this is not a ply file\n\x01\x02\x03", "garbage.ply", {}},
      {"garbage.stl", "\x01\x02", "garbage.stl", {}},
      {"miss.obj", kTetra, "empty", {"--bbox", "10", "10", "10", "11", "11", "11"}},
  };
  for (const Case& c : cases) {
    const std::string mesh =
        c.name == "missing.obj" ? dir.file(c.name) : dir.write(c.name, c.content);
    const std::string out = dir.file(c.name + ".lsvdag");
    std::vector<std::string> args = {mesh, out, "--levels", "5"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    AppRun r = runApp(kConvert, args);
    EXPECT_EQ(r.exitCode, 1) << c.name << ": " << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << c.name << ": " << r.err;
    EXPECT_TRUE(has(r.err, "lsvdag-convert: ")) << r.err;
    EXPECT_FALSE(fileExists(out)) << c.name;
  }
  // Only the inputs remain: no output, no temporary file.
  for (const std::string& n : listDir(dir.path())) {
    EXPECT_TRUE(n.find(".lsvdag") == std::string::npos) << "left behind: " << n;
  }
}

TEST(ConvertCli, FailureKeepsAnExistingOutputUntouched) {
  TempDir dir;
  const std::string out = dir.write("keep.lsvdag", "previous contents");
  const std::string bad = dir.write("bad.obj", "v 0 0 0\nf 1 1 7\n");
  AppRun r = runApp(kConvert, {bad, out, "--levels", "5", "--force"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(readBytes(out), "previous contents");
}

// An existing output (or --stats-json file) is kept unless --force; with it
// the file is replaced and keeps its mode, and a link is followed.
TEST(ConvertCli, AnExistingOutputIsKeptUnlessForced) {
  TempDir dir;
  const std::string out = dir.write("o.lsvdag", "old output");
  const std::string stats = dir.write("s.json", "old stats");
  const std::string fresh = dir.file("fresh.lsvdag");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {kSample, out, "--levels", "5"},
           {kSample, fresh, "--levels", "5", "--stats-json", stats}}) {
    AppRun r = runApp(kConvert, args);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_TRUE(has(r.err, "exists; it is kept. Give --force (-f) to overwrite it")) << r.err;
    EXPECT_EQ(readBytes(out), "old output");
    EXPECT_EQ(readBytes(stats), "old stats");
    EXPECT_FALSE(fileExists(fresh));
  }
  ASSERT_EQ(::chmod(out.c_str(), 0640), 0);
  AppRun r =
      runApp(kConvert, {kSample, out, "--levels", "5", "-q", "--force", "--stats-json", stats});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(readBytes(out), "old output");
  EXPECT_TRUE(has(readBytes(stats), "\"voxels\""));
  struct stat st;
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(listDir(dir.path()), (std::vector<std::string>{"o.lsvdag", "s.json"}));

  // Through a link: the file it names is replaced, the link stays.
  const std::string target = dir.write("target.lsvdag", "old target");
  const std::string link = dir.file("link.lsvdag");
  ASSERT_EQ(::symlink("target.lsvdag", link.c_str()), 0);
  r = runApp(kConvert, {kSample, link, "--levels", "5", "-q"});
  EXPECT_EQ(r.exitCode, 2) << "a link to an existing file is an existing output";
  r = runApp(kConvert, {kSample, link, "--levels", "5", "-q", "-f"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  ASSERT_EQ(::lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_EQ(readBytes(target), readBytes(out));
  // A link to nothing: an error naming it, nothing created.
  const std::string dangling = dir.file("dangling.lsvdag");
  ASSERT_EQ(::symlink("missing.lsvdag", dangling.c_str()), 0);
  r = runApp(kConvert, {kSample, dangling, "--levels", "5", "-q", "-f"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "dangling.lsvdag: a symbolic link to nothing")) << r.err;
  EXPECT_FALSE(fileExists(dir.file("missing.lsvdag")));
}

// A --bbox that cannot make a scene says what is wrong with the box.
TEST(ConvertCli, AnUnusableBoxSaysWhatIsWrongWithIt) {
  TempDir dir;
  const std::string out = dir.file("o.lsvdag");
  struct Case {
    std::vector<std::string> box;
    std::string says;
  } cases[] = {
      {{"0", "0", "0", "1e-154", "1e-154", "1e-154"},
       "no triangle meets the box [0 0 0, 1e-154 1e-154 1e-154] of the --bbox; the mesh lies in ["},
      {{"5", "5", "5", "6", "6", "6"}, "no triangle meets the box [5 5 5, 6 6 6]"},
      {{"-1e308", "-1e308", "-1e308", "1e308", "1e308", "1e308"},
       "its extent (max - min) inf is past what a double holds"},
      {{"1e15", "0", "0", "1e15", "1e-3", "1e-3"}, "too small to place at coordinates as large as"},
      {{"1", "1", "1", "1", "1", "1"}, "zero extent: min equals max on every axis"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {kSample, out, "--levels", "6", "--bbox"};
    args.insert(args.end(), c.box.begin(), c.box.end());
    AppRun r = runApp(kConvert, args);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_TRUE(has(r.err, c.says)) << r.err;
    EXPECT_FALSE(fileExists(out));
  }
}

TEST(ConvertCli, UnwritableOutputDirectoryIsAnIoError) {
  if (::geteuid() == 0) {
    // Root ignores directory permissions; a path under a regular file can never be created.
    TempDir dir;
    const std::string file = dir.write("plain", "x");
    AppRun r = runApp(kConvert, {kSample, file + "/out.lsvdag", "--levels", "5"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(has(r.err, "out.lsvdag")) << r.err;
    return;
  }
  TempDir dir;
  const std::string locked = dir.file("locked");
  ASSERT_EQ(::mkdir(locked.c_str(), 0500), 0);
  AppRun r = runApp(kConvert, {kSample, locked + "/out.lsvdag", "--levels", "5"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "out.lsvdag")) << r.err;
  EXPECT_TRUE(listDir(locked).empty());
  ::chmod(locked.c_str(), 0700);
}

// Two Dags with the same nodes (the transform may differ by float rounding).
::testing::AssertionResult sameNodes(const Dag& a, const Dag& b) {
  if (a.levels != b.levels) return ::testing::AssertionFailure() << "levels differ";
  if (a.leaves != b.leaves) return ::testing::AssertionFailure() << "leaves differ";
  for (size_t i = 0; i < a.interior.size(); ++i) {
    if (a.interior[i].masks != b.interior[i].masks ||
        a.interior[i].children != b.interior[i].children) {
      return ::testing::AssertionFailure() << "height " << i + 3 << " differs";
    }
  }
  return ::testing::AssertionSuccess();
}

class ConvertFormats : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = dir_.file("scene.lsvdag");
    AppRun r = runApp(kConvert, {kSample, scene_, "--levels", "7", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    Result<FileContents> f = readFile(scene_);
    ASSERT_TRUE(f.isOk());
    dag_ = f->dag;
  }
  Dag reread(const std::string& path) {
    Result<FileContents> f = readFile(path);
    EXPECT_TRUE(f.isOk()) << f.status().toString();
    return f.isOk() ? f->dag : Dag{};
  }
  TempDir dir_;
  std::string scene_;
  Dag dag_;
};

TEST_F(ConvertFormats, SvdagRoundTripKeepsEveryNode) {
  const std::string svdag = dir_.file("scene.svdag"), back = dir_.file("back.lsvdag");
  AppRun r = runApp(kConvert, {scene_, svdag, "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // The paper accounting is exactly that tool's layout: 44 header bytes + its words.
  EXPECT_EQ(readBytes(svdag).size(), 44 + dagSizes(dag_).paperBytes);
  r = runApp(kConvert, {svdag, back, "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Dag again = reread(back);
  EXPECT_TRUE(sameNodes(dag_, again));
  EXPECT_NEAR(again.transform.voxelSize, dag_.transform.voxelSize, 1e-6 * dag_.transform.voxelSize);
}

TEST_F(ConvertFormats, EsvdagAndSsvdagRoundTripsKeepEveryVoxel) {
  for (const char* ext : {".esvdag", ".ssvdag"}) {
    SCOPED_TRACE(ext);
    const bool symmetric = std::string(ext) == ".ssvdag";
    const std::string compact = dir_.file(std::string("scene") + ext);
    const std::string back = dir_.file(std::string("back") + ext + ".lsvdag");
    AppRun r = runApp(kConvert, {scene_, compact, "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string bytes = readBytes(compact);
    EXPECT_EQ(bytes.size(), io::kPaperCompactFixedBytes + io::paperCompactBytes(dag_, symmetric));
    auto direct = io::encodePaperCompact(dag_, symmetric);
    ASSERT_TRUE(direct.isOk());
    EXPECT_EQ(bytes, std::string(direct->begin(), direct->end()));
    r = runApp(kConvert, {compact, back, "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Dag again = reread(back);
    EXPECT_TRUE(sameNodes(dag_, again));
    EXPECT_EQ(voxelSet(again), voxelSet(dag_));
    EXPECT_NEAR(again.transform.voxelSize, dag_.transform.voxelSize,
                1e-6 * dag_.transform.voxelSize);
  }
}

TEST_F(ConvertFormats, VdbRoundTripKeepsEveryVoxelAndTheTransform) {
  // Voxel v of the scene is OpenVDB index v (no index origin recorded); the
  // re-import places its own voxel 0 at vdb.index_origin.
  std::vector<Voxel> original;
  forEachVoxel(dag_, [&](uint32_t x, uint32_t y, uint32_t z) { original.push_back({x, y, z}); });
  for (const char* type : {"mask", "bool"}) {
    const std::string vdb = dir_.file(std::string(type) + ".vdb"), back = dir_.file("back.lsvdag");
    AppRun r = runApp(kConvert, {scene_, vdb, "--vdb-type", type, "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runApp(kConvert, {vdb, back, "-q", "-f"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    Result<FileContents> again = readFile(back);
    ASSERT_TRUE(again.isOk());
    long long ox = 0, oy = 0, oz = 0;
    ASSERT_EQ(std::sscanf(again->info.metadata.at("vdb.index_origin").c_str(), "%lld %lld %lld",
                          &ox, &oy, &oz),
              3);
    std::vector<Voxel> shifted;
    forEachVoxel(again->dag, [&](uint32_t x, uint32_t y, uint32_t z) {
      shifted.push_back({static_cast<uint32_t>(x + ox), static_cast<uint32_t>(y + oy),
                         static_cast<uint32_t>(z + oz)});
    });
    EXPECT_TRUE(sameVoxels(sortedMorton(original), sortedMorton(shifted))) << type;
    // The same world placement: voxel 0 of the re-import sits at index_origin.
    const GridTransform& t = again->dag.transform;
    EXPECT_NEAR(t.voxelSize, dag_.transform.voxelSize, 1e-12);
    EXPECT_NEAR(t.origin[0], dag_.transform.origin[0] + static_cast<double>(ox) * t.voxelSize,
                1e-9);
    EXPECT_NEAR(t.origin[1], dag_.transform.origin[1] + static_cast<double>(oy) * t.voxelSize,
                1e-9);
    EXPECT_NEAR(t.origin[2], dag_.transform.origin[2] + static_cast<double>(oz) * t.voxelSize,
                1e-9);
    // And back to .lsvdag -> .vdb -> .lsvdag, now with the index origin recorded: identical nodes.
    const std::string vdb2 = dir_.file("again.vdb"), back2 = dir_.file("again.lsvdag");
    ASSERT_EQ(runApp(kConvert, {back, vdb2, "--vdb-type", type, "-q", "-f"}).exitCode, 0);
    ASSERT_EQ(runApp(kConvert, {vdb2, back2, "-q", "-f"}).exitCode, 0);
    EXPECT_TRUE(sameNodes(again->dag, reread(back2))) << type;
  }
}

TEST_F(ConvertFormats, UnknownGridNameListsTheGrids) {
  const std::string vdb = dir_.file("g.vdb");
  ASSERT_EQ(runApp(kConvert, {scene_, vdb, "-q"}).exitCode, 0);
  AppRun r = runApp(kConvert, {vdb, dir_.file("x.lsvdag"), "--grid", "nope"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "nope")) << r.err;
  EXPECT_TRUE(has(r.err, "voxels")) << r.err;
  EXPECT_FALSE(fileExists(dir_.file("x.lsvdag")));
}

TEST_F(ConvertFormats, LodCoarsensBeforeWriting) {
  const std::string out = dir_.file("lod.lsvdag");
  AppRun r = runApp(kConvert, {scene_, out, "--lod", "2", "-q"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  Result<Dag> expected = coarsen(dag_, 2);
  ASSERT_TRUE(expected.isOk());
  EXPECT_TRUE(identicalDags(*expected, reread(out)));
  r = runApp(kConvert, {scene_, dir_.file("lod.vdb"), "--lod", "9"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, "--lod 9")) << r.err;
}

TEST_F(ConvertFormats, BadSvdagAndVdbInputsFailCleanly) {
  const std::string svdag = dir_.write("bad.svdag", std::string(44, '\0'));
  AppRun r = runApp(kConvert, {svdag, dir_.file("a.lsvdag")});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "bad.svdag")) << r.err;
  const std::string vdb = dir_.write("bad.vdb", "not a vdb file");
  r = runApp(kConvert, {vdb, dir_.file("b.lsvdag")});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "bad.vdb")) << r.err;
  EXPECT_FALSE(fileExists(dir_.file("a.lsvdag")));
  EXPECT_FALSE(fileExists(dir_.file("b.lsvdag")));
}

TEST_F(ConvertFormats, BadEsvdagAndSsvdagInputsFailCleanly) {
  // A header only, and a valid file cut short by one byte.
  const std::string header = dir_.write("bad.esvdag", std::string(40, '\0'));
  AppRun r = runApp(kConvert, {header, dir_.file("a.lsvdag")});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "bad.esvdag")) << r.err;
  const std::string good = dir_.file("good.ssvdag");
  ASSERT_EQ(runApp(kConvert, {scene_, good, "-q"}).exitCode, 0);
  const std::string bytes = readBytes(good);
  const std::string cut = dir_.write("cut.ssvdag", bytes.substr(0, bytes.size() - 1));
  r = runApp(kConvert, {cut, dir_.file("b.ssvdag")});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "cut.ssvdag: ")) << r.err;
  EXPECT_FALSE(fileExists(dir_.file("a.lsvdag")));
  EXPECT_FALSE(fileExists(dir_.file("b.ssvdag")));
}

}  // namespace
}  // namespace lsvdag::testing
