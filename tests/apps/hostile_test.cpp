// The tools on hostile inputs (tests/data/hostile/README.md says what each
// file is): a clear error (exit 1) in bounded time and memory, never a crash,
// a hang or unbounded growth; and .vdb files damaged the same way, byte by
// byte.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kHostile = LSVDAG_HOSTILE_DIR;
const std::string kSample = LSVDAG_SAMPLE_MESH;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Under AddressSanitizer the reader's memory limit cannot be set (its shadow
// memory needs the address space): the sanitizer's allocator refuses large
// requests instead, as an ordinary allocation failure.
RunLimits sanitizerFriendly() {
  RunLimits l;
  const char* asan = std::getenv("ASAN_OPTIONS");
  l.environment.push_back(std::string("ASAN_OPTIONS=") + (asan ? std::string(asan) + ":" : "") +
                          "allocator_may_return_null=1:max_allocation_size_mb=2048");
  return l;
}

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// lsvdag-convert on tests/data/hostile/FILE with `options`: exit 1 within
// `seconds`, a message naming the file followed by `message`, and no output.
void expectRefused(const std::string& file, const std::vector<std::string>& options,
                   const std::string& message, double seconds) {
  SCOPED_TRACE(file);
  TempDir dir;
  std::vector<std::string> args = {kHostile + "/" + file, dir.file("o.lsvdag")};
  args.insert(args.end(), options.begin(), options.end());
  const auto start = std::chrono::steady_clock::now();
  AppRun r = runApp(kConvert, args, sanitizerFriendly());
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(has(r.err, file + message)) << r.err;
  EXPECT_LT(secondsSince(start), seconds);
  EXPECT_TRUE(listDir(dir.path()).empty());
}

TEST(Hostile, DamagedVdbFilesAreClearErrors) {
  struct Case {
    const char* file;
    const char* grid;
  } cases[] = {{"sphere-flip-huge-alloc.vdb", "ls"},
               {"sphere-flip-assert.vdb", "ls"},
               {"sphere-segv.vdb", "ls"},
               {"blosc-huge-alloc.vdb", "voxels"}};
  for (const Case& c : cases) {
    expectRefused(c.file, {"-q"}, std::string(": grid \"") + c.grid + "\": ", 30.0);
  }
}

// Mesh files found by fuzzing the readers through Draco (tests/data/hostile/
// README.md says what each did): each is a clear error at once, no output.
TEST(Hostile, DamagedMeshFilesAreClearErrors) {
  struct Case {
    const char* file;
    const char* message;
  } cases[] = {// Positions stored as booleans, a byte no bool: undefined behaviour in Draco.
               {"drc-bool-positions.drc", ": the vertex positions are stored as booleans"},
               // A face behind a '\r' in a comment: Draco read it and corrupted the heap.
               {"obj-cr-hidden-face.obj", ": the mesh has zero extent"},
               // A header claiming 189 M triangles in 48 bytes: Draco asked for 2.27 GB.
               {"drc-huge-counts.drc", ": the file is damaged: its header claims"},
               // The same in bitstream 1.255, whose counts are 32-bit words: 5.05 GB.
               {"drc-old-bitstream-counts.drc", ": the file is damaged: its header claims"},
               // The metadata flag set in bitstream 1.1 (which reads none): 5.5 GB.
               {"drc-metadata-flag-counts.drc", ": the file is damaged: its header claims"},
               // Two format lines: Draco read ASCII data as binary past its buffer.
               {"ply-two-formats.ply", ":5: a second format line"}};
  for (const Case& c : cases) expectRefused(c.file, {"--levels", "6"}, c.message, 5.0);
}

// Every one of a seeded set of single-byte changes of a valid .vdb file is
// read or refused with exit 0 or 1, and a refusal names the file.
TEST(Hostile, EveryChangedByteOfAVdbFileIsReadOrRefused) {
  TempDir dir;
  const std::string valid = dir.file("valid.vdb");
  ASSERT_EQ(runApp(kConvert, {kSample, valid, "--levels", "6", "-q"}).exitCode, 0);
  std::vector<std::string> sources = {readBytes(valid), readBytes(kHostile + "/sphere-segv.vdb")};
  std::mt19937_64 rng(15);
  int refused = 0, read = 0;
  for (size_t s = 0; s < sources.size(); ++s) {
    const std::string& bytes = sources[s];
    ASSERT_GT(bytes.size(), 1000u);
    for (int k = 0; k < 24; ++k) {
      std::string damaged = bytes;
      const size_t at = rng() % damaged.size();
      damaged[at] = static_cast<char>(damaged[at] ^ static_cast<char>(1 + rng() % 255));
      const std::string in = dir.write("damaged.vdb", damaged);
      const std::string out = dir.file("o.lsvdag");
      const auto start = std::chrono::steady_clock::now();
      AppRun r = runApp(kConvert, {in, out, "-q", "-f"}, sanitizerFriendly());
      SCOPED_TRACE("source " + std::to_string(s) + ", byte " + std::to_string(at));
      EXPECT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.exitCode << " " << r.err;
      if (r.exitCode == 1) {
        EXPECT_TRUE(has(r.err, in + ": ")) << r.err;
        EXPECT_FALSE(fileExists(out));
        ++refused;
      } else {
        ++read;
      }
      EXPECT_LT(secondsSince(start), 30.0);
      std::remove(out.c_str());
    }
  }
  EXPECT_GT(refused, 0);
}

// A valid file whose expanded scene is about 10^16 voxels: the .vdb export
// is refused at once with the figure and the coarsest level of detail that
// fits, instead of growing until the kernel ends it.
TEST(Hostile, AnExportThatCannotFitIsRefusedUpFront) {
  TempDir dir;
  const std::string out = dir.file("o.vdb");
  const auto start = std::chrono::steady_clock::now();
  AppRun r = runApp(kConvert,
                    {kHostile + "/lattice-L20-valid.lsvdag", out, "--memory-limit", "256M", "-q"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(has(r.err, "o.vdb: cannot export: the OpenVDB grid would take about ")) << r.err;
  EXPECT_TRUE(has(r.err, "e+15 leaves of 8^3 voxels")) << r.err;
  EXPECT_TRUE(has(r.err, "a coarser level of detail fits (--lod ")) << r.err;
  EXPECT_LT(secondsSince(start), 10.0);
  EXPECT_TRUE(listDir(dir.path()).empty());
  // The suggested level of detail does fit.
  const size_t at = r.err.find("--lod ") + 6;
  const std::string lod = r.err.substr(at, r.err.find(')', at) - at);
  r = runApp(kConvert, {kHostile + "/lattice-L20-valid.lsvdag", out, "--memory-limit", "256M",
                        "--lod", lod, "-q"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
}

// A leaf without voxels (no valid file holds one) hollows the lattice out:
// rendering stops at the first ray that meets one, with an error naming the
// file, instead of tracing for an hour.
TEST(Hostile, RenderingADamagedNodeSectionStopsWithAnError) {
  TempDir dir;
  const std::string kRender = LSVDAG_RENDER_EXE;
  const std::string png = dir.file("o.png");
  const auto start = std::chrono::steady_clock::now();
  AppRun r = runApp(kRender, {kHostile + "/hollow-L20-zero-leaf.lsvdag", "-o", png, "-f", "--width",
                              "800", "--height", "600", "-q"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(has(r.err, "hollow-L20-zero-leaf.lsvdag: the node data is damaged")) << r.err;
  EXPECT_LT(secondsSince(start), 20.0);
  EXPECT_TRUE(listDir(dir.path()).empty());
  // The valid lattice renders.
  r = runApp(kRender, {kHostile + "/lattice-L20-valid.lsvdag", "-o", png, "-f", "--width", "160",
                       "--height", "120", "-q"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
}

}  // namespace
}  // namespace lsvdag::testing
