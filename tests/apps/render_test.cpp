// lsvdag-render run as a program: a golden image, what pixels must show,
// --compare, --lod, determinism, and errors that leave no file behind.
#include <gtest/gtest.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "lsvdag/format.h"
#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kRender = LSVDAG_RENDER_EXE;
const std::string kGoldenPng = LSVDAG_RENDER_GOLDEN;

using V3 = std::array<double, 3>;
using Rgb = std::array<uint8_t, 3>;

constexpr Rgb kBackground = {236, 239, 244};
constexpr double kPi = 3.14159265358979323846;

// Every scene here: 16^3 voxels, voxel (i, j, k) is the world box
// kOrigin + [i, i+1) * kVoxel x ...
constexpr int kLevels = 4;
constexpr V3 kOrigin = {10.0, 20.0, 30.0};
constexpr double kVoxel = 0.25;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::vector<Voxel> box(const Voxel& lo, const Voxel& hi) {
  std::vector<Voxel> v;
  for (uint32_t x = lo[0]; x < hi[0]; ++x)
    for (uint32_t y = lo[1]; y < hi[1]; ++y)
      for (uint32_t z = lo[2]; z < hi[2]; ++z) v.push_back({x, y, z});
  return v;
}

std::string writeScene(const TempDir& dir, const std::string& name,
                       const std::vector<Voxel>& voxels, int levels = kLevels) {
  Dag dag = buildFromVoxels(levels, voxels);
  dag.transform.origin[0] = kOrigin[0];
  dag.transform.origin[1] = kOrigin[1];
  dag.transform.origin[2] = kOrigin[2];
  dag.transform.voxelSize = kVoxel;
  const std::string path = dir.file(name);
  const Status s = writeFile(path, dag, {});
  EXPECT_TRUE(s.isOk()) << s.toString();
  return path;
}

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  Rgb at(int x, int y) const {
    const size_t i = 3 * (static_cast<size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
  bool isRed(int x, int y) const {
    const Rgb c = at(x, y);
    return c[0] > 0 && c[1] == 0 && c[2] == 0;
  }
};

// Decodes an 8-bit RGB PNG; fails the test for anything else.
Image readPng(const std::string& path) {
  Image img;
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    ADD_FAILURE() << path << ": " << png.message;
    return img;
  }
  EXPECT_EQ(png.format, static_cast<png_uint_32>(PNG_FORMAT_RGB)) << path << " is not 8-bit RGB";
  png.format = PNG_FORMAT_RGB;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr)) {
    ADD_FAILURE() << path << ": " << png.message;
    img = Image{};
  }
  png_image_free(&png);
  return img;
}

// The camera as lsvdag-render --help documents it.
struct Camera {
  V3 eye, target;
  double fov = 40;
  int width = 64, height = 48;

  std::vector<std::string> args() const {
    return {"--eye",         text(eye[0]),
            text(eye[1]),    text(eye[2]),
            "--target",      text(target[0]),
            text(target[1]), text(target[2]),
            "--fov",         text(fov),
            "--width",       std::to_string(width),
            "--height",      std::to_string(height)};
  }

  V3 direction(int x, int y) const {
    V3 f = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    const double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (double& c : f) c /= fl;
    V3 up = {0, 1, 0};
    V3 r = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
    double rl = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (rl < 1e-6) {
      up = {0, 0, 1};
      r = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
      rl = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    }
    for (double& c : r) c /= rl;
    const V3 u = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]};
    const double t = std::tan(fov * kPi / 360.0);
    const double sx = (2.0 * (x + 0.5) / width - 1.0) * t * width / height;
    const double sy = (1.0 - 2.0 * (y + 0.5) / height) * t;
    return {f[0] + sx * r[0] + sy * u[0], f[1] + sx * r[1] + sy * u[1],
            f[2] + sx * r[2] + sy * u[2]};
  }
};

// The world box of the voxels [lo, hi), grown by `margin` (shrunk when negative).
struct WorldBox {
  V3 lo, hi;
};
WorldBox worldBox(const Voxel& lo, const Voxel& hi, double margin) {
  WorldBox b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = kOrigin[a] + lo[a] * kVoxel - margin;
    b.hi[a] = kOrigin[a] + hi[a] * kVoxel + margin;
  }
  return b;
}

bool rayMeetsBox(const V3& o, const V3& d, const WorldBox& b) {
  double t0 = 0, t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return false;
      continue;
    }
    double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

enum class Meets { kClearlyYes, kClearlyNo, kBorderline };
// Whether the ray of pixel (x, y) meets the voxel box [lo, hi), with a margin
// for rays that graze an edge.
Meets pixelMeets(const Camera& cam, int x, int y, const Voxel& lo, const Voxel& hi) {
  constexpr double kMargin = 1e-4;
  const V3 d = cam.direction(x, y);
  if (rayMeetsBox(cam.eye, d, worldBox(lo, hi, -kMargin))) return Meets::kClearlyYes;
  if (!rayMeetsBox(cam.eye, d, worldBox(lo, hi, kMargin))) return Meets::kClearlyNo;
  return Meets::kBorderline;
}

AppRun render(const std::string& scene, const std::string& out, const Camera& cam,
              std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {scene, "-o", out, "-q"};
  const std::vector<std::string> c = cam.args();
  args.insert(args.end(), c.begin(), c.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return runApp(kRender, args);
}

// A block of voxels [4, 12)^3 seen straight along -z from a little off its axis.
const Voxel kBlockLo = {4, 4, 4}, kBlockHi = {12, 12, 12};
const Camera kFront = {{12.03, 22.07, 40.0}, {12.03, 22.07, 32.0}, 40, 64, 48};

TEST(RenderCli, HelpDocumentsCameraAndCompareRule) {
  AppRun r = runApp(kRender, {"--help"});
  EXPECT_EQ(r.exitCode, 0);
  for (const char* part : {"--eye", "--target", "--fov", "--lod", "--compare", "--stats",
                           "--threads", "(x + 0.5, y + 0.5)", "red", "different cells"}) {
    EXPECT_TRUE(has(r.out, part)) << part;
  }
  r = runApp(kRender, {"--version"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(has(r.out, "lsvdag-render 0.1.0"));
}

TEST(RenderCli, PixelsThatMeetTheSceneAreShadedAndTheOthersAreBackground) {
  TempDir dir;
  const std::string scene = writeScene(dir, "block.lsvdag", box(kBlockLo, kBlockHi));
  const std::string out = dir.file("block.png");
  AppRun r = render(scene, out, kFront);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const Image img = readPng(out);
  ASSERT_EQ(img.width, 64);
  ASSERT_EQ(img.height, 48);
  // The centre ray obviously hits, the corner ray obviously misses.
  EXPECT_NE(img.at(32, 24), kBackground);
  EXPECT_EQ(img.at(0, 0), kBackground);
  // Every ray enters through the front face (+z): one colour for all hits.
  int hits = 0, borderline = 0;
  const Rgb front = img.at(32, 24);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      switch (pixelMeets(kFront, x, y, kBlockLo, kBlockHi)) {
        case Meets::kClearlyYes:
          ++hits;
          EXPECT_EQ(img.at(x, y), front) << x << "," << y;
          break;
        case Meets::kClearlyNo:
          EXPECT_EQ(img.at(x, y), kBackground) << x << "," << y;
          break;
        case Meets::kBorderline:
          ++borderline;
          break;
      }
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_LE(borderline, 4);
}

TEST(RenderCli, MatchesTheGoldenImagePixelForPixel) {
  // A floor, a pillar and a stepped pyramid, seen from above at a diagonal.
  std::vector<Voxel> v = box({0, 0, 0}, {16, 2, 16});
  for (const Voxel& p : box({2, 2, 2}, {5, 11, 5})) v.push_back(p);
  for (uint32_t s = 0; s < 4; ++s)
    for (const Voxel& p : box({7 + s, 2 + s, 7 + s}, {15 - s, 3 + s, 15 - s})) v.push_back(p);
  TempDir dir;
  const std::string scene = writeScene(dir, "golden.lsvdag", v);
  const std::string out = dir.file("golden.png");
  const Camera cam = {{15.3, 24.0, 36.8}, {12.0, 21.0, 32.0}, 45, 64, 48};
  AppRun r = render(scene, out, cam);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  if (const char* update = std::getenv("LSVDAG_UPDATE_RENDER_GOLDEN"); update && *update == '1') {
    std::ofstream(kGoldenPng, std::ios::binary) << readBytes(out);
    GTEST_SKIP() << "wrote " << kGoldenPng;
  }
  ASSERT_TRUE(fileExists(kGoldenPng))
      << kGoldenPng
      << " is missing; LSVDAG_UPDATE_RENDER_GOLDEN=1 writes it (tests/data/README.md)";
  const Image golden = readPng(kGoldenPng);
  const Image img = readPng(out);
  ASSERT_EQ(img.width, golden.width);
  ASSERT_EQ(img.height, golden.height);
  int differing = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) differing += img.at(x, y) != golden.at(x, y);
  EXPECT_EQ(differing, 0) << "pixels differing from " << kGoldenPng;
  // The scene shows three face orientations and the background.
  std::vector<Rgb> colours;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (std::find(colours.begin(), colours.end(), img.at(x, y)) == colours.end())
        colours.push_back(img.at(x, y));
    }
  }
  EXPECT_EQ(colours.size(), 4u);
  EXPECT_NE(std::find(colours.begin(), colours.end(), kBackground), colours.end());
}

TEST(RenderCli, OutputIsTheSameForAnyThreadCount) {
  TempDir dir;
  const std::string scene = writeScene(dir, "block.lsvdag", box(kBlockLo, kBlockHi));
  const Camera diagonal = {{16.0, 25.0, 37.0}, {12.0, 22.0, 32.0}, 50, 97, 61};
  std::string reference;
  for (const char* threads : {"1", "2", "3", "0"}) {
    const std::string out = dir.file(std::string("t") + threads + ".png");
    AppRun r = render(scene, out, diagonal, {"-j", threads});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string bytes = readBytes(out);
    ASSERT_FALSE(bytes.empty());
    if (reference.empty()) reference = bytes;
    EXPECT_EQ(bytes, reference) << "-j " << threads;
  }
}

TEST(RenderCli, CompareWithItselfHasNoRedPixel) {
  TempDir dir;
  const std::string scene = writeScene(dir, "block.lsvdag", box(kBlockLo, kBlockHi));
  const std::string plain = dir.file("plain.png"), same = dir.file("same.png");
  ASSERT_EQ(render(scene, plain, kFront).exitCode, 0);
  std::vector<std::string> args = {scene, "-o", same, "--compare", scene};
  for (const std::string& a : kFront.args()) args.push_back(a);
  AppRun r = runApp(kRender, args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "0 of 3072 pixels changed")) << r.out;
  const Image a = readPng(plain), b = readPng(same);
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  EXPECT_TRUE(a.rgb == b.rgb);
}

TEST(RenderCli, CompareMarksExactlyThePixelsWhoseFirstHitChanged) {
  TempDir dir;
  // B is A plus a 2x2 tile of voxels lying on A's front face.
  const Voxel tileLo = {6, 6, 12}, tileHi = {8, 8, 13};
  std::vector<Voxel> withTile = box(kBlockLo, kBlockHi);
  for (const Voxel& p : box(tileLo, tileHi)) withTile.push_back(p);
  const std::string a = writeScene(dir, "a.lsvdag", box(kBlockLo, kBlockHi));
  const std::string b = writeScene(dir, "b.lsvdag", withTile);
  const std::string plain = dir.file("a.png"), cmp = dir.file("cmp.png");
  ASSERT_EQ(render(a, plain, kFront).exitCode, 0);
  AppRun r = render(a, cmp, kFront, {"--compare", b});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Image base = readPng(plain), img = readPng(cmp);
  ASSERT_EQ(img.width, 64);
  int red = 0, borderline = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const Meets m = pixelMeets(kFront, x, y, tileLo, tileHi);
      if (m == Meets::kBorderline) {
        ++borderline;
        continue;
      }
      const bool expectRed = m == Meets::kClearlyYes;
      EXPECT_EQ(img.isRed(x, y), expectRed) << x << "," << y;
      if (expectRed) {
        ++red;
      } else {
        EXPECT_EQ(img.at(x, y), base.at(x, y)) << x << "," << y;
      }
    }
  }
  EXPECT_GT(red, 4);
  EXPECT_LE(borderline, 4);
  // Red never comes out of plain shading or the background.
  for (int y = 0; y < base.height; ++y)
    for (int x = 0; x < base.width; ++x) EXPECT_FALSE(base.isRed(x, y));
  // The summary counts them, and --stats counts the rays of both scenes.
  r = render(a, cmp, kFront, {"--compare", b, "--stats"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "rays 6144 ")) << r.out;
  r = runApp(kRender,
             {a, "-o", cmp, "--compare", b, "--eye", text(kFront.eye[0]), text(kFront.eye[1]),
              text(kFront.eye[2]), "--target", text(kFront.target[0]), text(kFront.target[1]),
              text(kFront.target[2]), "--width", "64", "--height", "48"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, " of 3072 pixels changed (red)")) << r.out;
  EXPECT_FALSE(has(r.out, " 0 of 3072")) << r.out;
}

TEST(RenderCli, CoarserLodRendersTheEnclosingCell) {
  TempDir dir;
  // One voxel; its cell is [4, 6)^3 at lod 1 and [4, 8)^3 at lod 2.
  const std::string scene = writeScene(dir, "one.lsvdag", {{5, 5, 5}});
  const Camera cam = {{11.52, 21.47, 36.0}, {11.52, 21.47, 31.0}, 30, 64, 48};
  const Voxel cellLo[3] = {{5, 5, 5}, {4, 4, 4}, {4, 4, 4}};
  const Voxel cellHi[3] = {{6, 6, 6}, {6, 6, 6}, {8, 8, 8}};
  std::vector<Image> images;
  for (int lod = 0; lod <= 2; ++lod) {
    const std::string out = dir.file("lod" + std::to_string(lod) + ".png");
    AppRun r = render(scene, out, cam, {"--lod", std::to_string(lod)});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    images.push_back(readPng(out));
    const Image& img = images.back();
    ASSERT_EQ(img.width, 64);
    int hits = 0, borderline = 0;
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const Meets m = pixelMeets(cam, x, y, cellLo[lod], cellHi[lod]);
        if (m == Meets::kBorderline) {
          ++borderline;
        } else {
          EXPECT_EQ(img.at(x, y) != kBackground, m == Meets::kClearlyYes)
              << "lod " << lod << " pixel " << x << "," << y;
          hits += m == Meets::kClearlyYes;
        }
      }
    }
    EXPECT_GT(hits, 0) << lod;
    EXPECT_LE(borderline, 4) << lod;
  }
  // Each coarser image covers the finer one, and more.
  for (int lod = 1; lod <= 2; ++lod) {
    int finer = 0, coarser = 0;
    for (int y = 0; y < 48; ++y) {
      for (int x = 0; x < 64; ++x) {
        const bool f = images[lod - 1].at(x, y) != kBackground;
        const bool c = images[lod].at(x, y) != kBackground;
        EXPECT_TRUE(!f || c) << "lod " << lod << " pixel " << x << "," << y;
        finer += f;
        coarser += c;
      }
    }
    EXPECT_GT(coarser, finer) << lod;
  }
  // --lod equal to the levels renders the whole scene cube.
  const std::string top = dir.file("top.png");
  ASSERT_EQ(render(scene, top, kFront, {"--lod", "4"}).exitCode, 0);
  EXPECT_NE(readPng(top).at(32, 24), kBackground);
}

TEST(RenderCli, DefaultCameraFramesTheSceneAndStatsPrintRays) {
  TempDir dir;
  const std::string scene = writeScene(dir, "block.lsvdag", box(kBlockLo, kBlockHi));
  const std::string out = dir.file("default.png");
  AppRun r = runApp(kRender, {scene, "-o", out, "--width", "80", "--height", "60", "--stats"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, out + ": 80x60, lod 0, --eye ")) << r.out;
  EXPECT_TRUE(has(r.out, "--target 12 22 32 --fov 40")) << r.out;
  EXPECT_TRUE(has(r.out, "rays 4800 ")) << r.out;
  EXPECT_TRUE(has(r.out, " rays/s ")) << r.out;
  const Image img = readPng(out);
  ASSERT_EQ(img.width, 80);
  // The block is in the middle, and the border of the image is background.
  EXPECT_NE(img.at(40, 30), kBackground);
  int shaded = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const bool border = x == 0 || y == 0 || x == img.width - 1 || y == img.height - 1;
      EXPECT_TRUE(!border || img.at(x, y) == kBackground) << x << "," << y;
      shaded += img.at(x, y) != kBackground;
    }
  }
  EXPECT_GT(shaded, img.width * img.height / 8);
  // Quiet with --stats prints only the stats line.
  r = runApp(kRender, {scene, "-o", out, "-q", "--stats", "--width", "8", "--height", "8"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.out.rfind("rays 64 ", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

TEST(RenderCli, BadInputsAndOptionsFailCleanlyAndLeaveNoFile) {
  TempDir dir;
  const std::string scene = writeScene(dir, "s.lsvdag", box(kBlockLo, kBlockHi));
  const std::string deeper = writeScene(dir, "deeper.lsvdag", {{1, 2, 3}}, 5);
  const std::string garbage = dir.write("garbage.lsvdag", "this is not a scene file\x01\x02");
  const std::string whole = readBytes(scene);
  const std::string truncated = dir.write("truncated.lsvdag", whole.substr(0, whole.size() / 2));
  const std::string plain = dir.write("plain", "x");
  const std::string out = dir.file("out.png");
  struct Case {
    std::vector<std::string> args;
    int exitCode;
    std::string message;
  } cases[] = {
      {{dir.file("missing.lsvdag"), "-o", out}, 1, "missing.lsvdag"},
      {{garbage, "-o", out}, 1, "garbage.lsvdag"},
      {{truncated, "-o", out}, 1, "truncated.lsvdag"},
      {{scene, "-o", out, "--width", "0"}, 2, "--width"},
      {{scene, "-o", out, "--height", "0"}, 2, "--height"},
      {{scene, "-o", out, "--width", "-3"}, 2, "--width"},
      {{scene, "-o", out, "--fov", "0"}, 2, "--fov 0 is outside (0, 180)"},
      {{scene, "-o", out, "--fov", "180"}, 2, "--fov 180 is outside (0, 180)"},
      {{scene, "-o", out, "--fov", "-10"}, 2, "--fov"},
      {{scene, "-o", out, "--fov", "nan"}, 2, "--fov"},
      {{scene, "-o", out, "--lod", "5"}, 2, "--lod 5 exceeds the 4 levels"},
      {{scene, "-o", out, "--lod", "-1"}, 2, "--lod"},
      {{scene, "-o", out, "--compare", deeper}, 1, "--compare needs the same levels"},
      {{scene, "-o", out, "--compare", dir.file("nope.lsvdag")}, 1, "nope.lsvdag"},
      {{scene, "-o", out, "--compare", garbage}, 1, "garbage.lsvdag"},
      {{scene, "-o", out, "--eye", "1", "2", "3", "--target", "1", "2", "3"}, 2, "must differ"},
      {{scene, "-o", out, "--eye", "1", "2"}, 2, "--eye"},
      {{scene, "-o", out, "--eye", "1", "inf", "2"}, 2, "finite"},
      {{scene, "-o", out, "-j", "-2"}, 2, "--threads"},
      {{scene, "-o", dir.file("out.ppm")}, 2, "must end in .png"},
      {{scene}, 2, "--output is required"},
      {{scene, "-o", out, "--frobnicate"}, 2, "frobnicate"},
      {{scene, "-o", plain + "/out.png"}, 1, "plain/out.png"},
      {{scene, "-o", dir.path() + "/no-such-dir/out.png"}, 1, "no-such-dir/out.png"},
  };
  for (const Case& c : cases) {
    AppRun r = runApp(kRender, c.args);
    EXPECT_EQ(r.exitCode, c.exitCode) << c.message << ": " << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << "stderr: " << r.err;
    EXPECT_TRUE(has(r.err, "lsvdag-render: ")) << r.err;
    EXPECT_FALSE(fileExists(out)) << c.message;
  }
  // Only the inputs remain: no output, no temporary file.
  for (const std::string& n : listDir(dir.path())) {
    EXPECT_EQ(n.find(".png"), std::string::npos) << "left behind: " << n;
  }
}

TEST(RenderCli, FailureKeepsAnExistingOutputUntouched) {
  TempDir dir;
  const std::string scene = writeScene(dir, "s.lsvdag", box(kBlockLo, kBlockHi));
  const std::string deeper = writeScene(dir, "deeper.lsvdag", {{1, 2, 3}}, 5);
  const std::string out = dir.write("keep.png", "previous contents");
  EXPECT_EQ(runApp(kRender, {scene, "-o", out, "--compare", deeper}).exitCode, 1);
  EXPECT_EQ(runApp(kRender, {scene, "-o", out, "--fov", "200"}).exitCode, 2);
  EXPECT_EQ(readBytes(out), "previous contents");
  // An existing directory at the output path: the rename fails, nothing is left.
  const std::string sub = dir.file("sub.png");
  ASSERT_EQ(::mkdir(sub.c_str(), 0700), 0);
  AppRun r = runApp(kRender, {scene, "-o", sub});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "sub.png")) << r.err;
  for (const std::string& n : listDir(dir.path()))
    EXPECT_TRUE(n == "keep.png" || n == "sub.png" || n.find(".png") == std::string::npos) << n;
}

}  // namespace
}  // namespace lsvdag::testing
