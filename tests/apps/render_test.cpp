// lsvdag-render run as a program: a golden image, what pixels must show,
// --compare, --lod, determinism, the up axis, ortho, supersampling, the
// default framing, the colour modes, Ctrl-C, and errors that leave no file
// behind.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <png.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "lsvdag/encoding.h"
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
  std::vector<std::string> args = {scene, "-o", out, "-q", "-f"};
  const std::vector<std::string> c = cam.args();
  args.insert(args.end(), c.begin(), c.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return runApp(kRender, args);
}

// The pixels that are not background: their bounding rectangle, [x0, x1) x [y0, y1).
struct Bounds {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = 0, y1 = 0;
  int count = 0;
};
Bounds shadedBounds(const Image& img) {
  Bounds b;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (img.at(x, y) == kBackground) continue;
      ++b.count;
      b.x0 = std::min(b.x0, x);
      b.y0 = std::min(b.y0, y);
      b.x1 = std::max(b.x1, x + 1);
      b.y1 = std::max(b.y1, y + 1);
    }
  }
  return b;
}

// The default framing: the scene (a solid box here, so its occupied box) lies
// inside the frame, its border is background, and it covers at least 80 % of
// the width or the height.
void expectFramed(const Image& img, const std::string& what) {
  const Bounds b = shadedBounds(img);
  ASSERT_GT(b.count, 0) << what;
  EXPECT_GE(b.x0, 1) << what;
  EXPECT_GE(b.y0, 1) << what;
  EXPECT_LE(b.x1, img.width - 1) << what;
  EXPECT_LE(b.y1, img.height - 1) << what;
  const bool fills = b.x1 - b.x0 >= 0.8 * img.width || b.y1 - b.y0 >= 0.8 * img.height;
  EXPECT_TRUE(fills) << what << ": shaded " << b.x0 << ".." << b.x1 << " x " << b.y0 << ".." << b.y1
                     << " of " << img.width << "x" << img.height;
}

int differingPixels(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) return -1;
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) n += a.at(x, y) != b.at(x, y);
  return n;
}

// The arguments after "--eye" of a summary line: the camera to repeat.
std::vector<std::string> summaryCamera(const std::string& out) {
  const size_t at = out.find("--eye ");
  std::vector<std::string> args;
  if (at == std::string::npos) return args;
  std::string rest = out.substr(at, out.find_first_of(",\n", at) - at);
  size_t i = 0;
  while (i < rest.size()) {
    const size_t j = rest.find(' ', i);
    args.push_back(rest.substr(i, j == std::string::npos ? std::string::npos : j - i));
    if (j == std::string::npos) break;
    i = j + 1;
  }
  return args;
}

// A floor, a pillar and a stepped pyramid (the golden scene).
std::vector<Voxel> landscape() {
  std::vector<Voxel> v = box({0, 0, 0}, {16, 2, 16});
  for (const Voxel& p : box({2, 2, 2}, {5, 11, 5})) v.push_back(p);
  for (uint32_t s = 0; s < 4; ++s)
    for (const Voxel& p : box({7 + s, 2 + s, 7 + s}, {15 - s, 3 + s, 15 - s})) v.push_back(p);
  return v;
}

// The scene turned so that its +y goes to +z (--up z: (x, y, z) -> (x, -z, y))
// or to +x (--up x: (x, y, z) -> (y, -x, z)), in the 16^3 grid.
std::vector<Voxel> turned(const std::vector<Voxel>& v, char up) {
  constexpr uint32_t kLast = (1u << kLevels) - 1;
  std::vector<Voxel> out;
  for (const Voxel& p : v) {
    out.push_back(up == 'z' ? Voxel{p[0], kLast - p[2], p[1]} : Voxel{p[1], kLast - p[0], p[2]});
  }
  return out;
}

// The colour ramp of --color height and refcount, as --help gives it.
std::array<double, 3> rampAt(double t) {
  constexpr double kStops[5][3] = {{0.17, 0.32, 0.76},
                                   {0.15, 0.70, 0.80},
                                   {0.35, 0.75, 0.30},
                                   {0.95, 0.85, 0.25},
                                   {0.85, 0.25, 0.15}};
  const double x = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(x));
  const double f = x - i;
  std::array<double, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k]);
  return c;
}

// Lambert intensity of a face with outward normal along +axis (sign +1) or
// -axis, lit from 0.3 right + 1 up + 0.5 front of --up y with 20 % ambient.
double intensity(int axis, int sign) {
  const double light[3] = {0.3, 1.0, 0.5};
  const double len = std::sqrt(0.3 * 0.3 + 1.0 + 0.25);
  return 0.2 + 0.8 * std::max(0.0, sign * light[axis] / len);
}

Rgb to8(const std::array<double, 3>& c, double scale) {
  Rgb out{};
  for (int k = 0; k < 3; ++k)
    out[k] = static_cast<uint8_t>(std::lround(255 * std::clamp(c[k] * scale, 0.0, 1.0)));
  return out;
}

bool near(const Rgb& a, const Rgb& b) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int{a[k]} - int{b[k]}) > 1) return false;
  return true;
}

std::string rgbText(const Rgb& c) {
  return "(" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + ")";
}

// A block of voxels [4, 12)^3 seen straight along -z from a little off its axis.
const Voxel kBlockLo = {4, 4, 4}, kBlockHi = {12, 12, 12};
const Camera kFront = {{12.03, 22.07, 40.0}, {12.03, 22.07, 32.0}, 40, 64, 48};

TEST(RenderCli, HelpDocumentsCameraAndCompareRule) {
  AppRun r = runApp(kRender, {"--help"});
  EXPECT_EQ(r.exitCode, 0);
  for (const char* part : {"--eye",
                           "--target",
                           "--fov",
                           "--lod",
                           "--compare",
                           "--stats",
                           "--threads",
                           "(x + 0.5, y + 0.5)",
                           "red",
                           "different cells",
                           "--up",
                           "--ortho",
                           "--ortho-width",
                           "--samples",
                           "[x + i / N, x + (i + 1) / N)",
                           "--color",
                           "shade",
                           "normal",
                           "height",
                           "refcount",
                           "--refcount-height",
                           "ln c / ln cmax",
                           "130 interrupted"}) {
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
  for (const char* samples : {"1", "3"}) {
    std::string reference;
    for (const char* threads : {"1", "2", "3", "0"}) {
      const std::string out = dir.file(std::string("t") + threads + ".png");
      AppRun r = render(scene, out, diagonal, {"-j", threads, "--samples", samples});
      ASSERT_EQ(r.exitCode, 0) << r.err;
      const std::string bytes = readBytes(out);
      ASSERT_FALSE(bytes.empty());
      if (reference.empty()) reference = bytes;
      EXPECT_EQ(bytes, reference) << "-j " << threads << " --samples " << samples;
    }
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
             {a, "-o", cmp, "-f", "--compare", b, "--eye", text(kFront.eye[0]), text(kFront.eye[1]),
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
  AppRun r =
      runApp(kRender, {scene, "-o", out, "-f", "--width", "80", "--height", "60", "--stats"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, out + ": 80x60, lod 0, --eye ")) << r.out;
  EXPECT_TRUE(has(r.out, " --up y --fov 40\n")) << r.out;
  EXPECT_TRUE(has(r.out, "rays 4800 ")) << r.out;
  EXPECT_TRUE(has(r.out, " rays/s ")) << r.out;
  const Image img = readPng(out);
  ASSERT_EQ(img.width, 80);
  EXPECT_NE(img.at(40, 30), kBackground);
  expectFramed(img, "block");
  // Quiet with --stats prints only the stats line.
  r = runApp(kRender, {scene, "-o", out, "-f", "-q", "--stats", "--width", "8", "--height", "8"});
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
      {{scene, "-o", out, "--up", "w"}, 2, "--up w: must be x, y or z"},
      {{scene, "-o", out, "--up", "-y"}, 2, "--up -y: must be x, y or z"},
      {{scene, "-o", out, "--samples", "0"}, 2, "--samples 0 is outside 1..16"},
      {{scene, "-o", out, "--samples", "17"}, 2, "--samples 17 is outside 1..16"},
      {{scene, "-o", out, "--samples", "two"}, 2, "--samples"},
      {{scene, "-o", out, "--color", "foo"},
       2,
       "--color foo: must be shade, normal, height or refcount"},
      {{scene, "-o", out, "--ortho-width", "3"}, 2, "--ortho-width needs --ortho"},
      {{scene, "-o", out, "--ortho", "--ortho-width", "0"}, 2, "--ortho-width 0 must be"},
      {{scene, "-o", out, "--ortho", "--ortho-width", "inf"}, 2, "--ortho-width inf must be"},
      {{scene, "-o", out, "--refcount-height", "3"}, 2, "--refcount-height needs --color refcount"},
      {{scene, "-o", out, "--color", "refcount", "--refcount-height", "5"},
       2,
       "--refcount-height 5 is outside 2..4"},
      {{scene, "-o", out, "--color", "refcount", "--refcount-height", "1"},
       2,
       "--refcount-height 1 is outside 2..4"},
      {{scene, "-o", out, "--color", "refcount", "--lod", "2", "--refcount-height", "2"},
       2,
       "--refcount-height 2 is outside 3..4"},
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
  EXPECT_EQ(runApp(kRender, {scene, "-o", out, "-f", "--compare", deeper}).exitCode, 1);
  EXPECT_EQ(runApp(kRender, {scene, "-o", out, "-f", "--fov", "200"}).exitCode, 2);
  EXPECT_EQ(readBytes(out), "previous contents");
  // An existing directory at the output path: the rename fails, nothing is left.
  const std::string sub = dir.file("sub.png");
  ASSERT_EQ(::mkdir(sub.c_str(), 0700), 0);
  AppRun r = runApp(kRender, {scene, "-o", sub, "-f"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "sub.png")) << r.err;
  for (const std::string& n : listDir(dir.path()))
    EXPECT_TRUE(n == "keep.png" || n == "sub.png" || n.find(".png") == std::string::npos) << n;
}

TEST(RenderCli, DefaultFramingFillsTheFrameForAnyUpAxisAndProjection) {
  TempDir dir;
  // The block, a flat slab off the centre and a small box in a corner: the
  // occupied box is found tightly and framed wherever it is.
  const std::vector<std::pair<std::string, std::vector<Voxel>>> scenes = {
      {"block", box(kBlockLo, kBlockHi)},
      {"slab", box({1, 9, 2}, {15, 11, 14})},
      {"corner", box({12, 1, 13}, {15, 3, 16})}};
  for (const auto& [name, voxels] : scenes) {
    const std::string scene = writeScene(dir, name + ".lsvdag", voxels);
    for (const char* up : {"x", "y", "z"}) {
      for (bool ortho : {false, true}) {
        const std::string what = name + " --up " + up + (ortho ? " --ortho" : "");
        const std::string out = dir.file(name + up + (ortho ? "o" : "p") + ".png");
        std::vector<std::string> args = {scene,      "-o", out,    "--width", "80",
                                         "--height", "60", "--up", up};
        if (ortho) args.push_back("--ortho");
        AppRun r = runApp(kRender, args);
        ASSERT_EQ(r.exitCode, 0) << what << ": " << r.err;
        EXPECT_TRUE(has(r.out, std::string(" --up ") + up)) << r.out;
        EXPECT_EQ(has(r.out, " --ortho --ortho-width "), ortho) << r.out;
        expectFramed(readPng(out), what);
      }
    }
  }
}

TEST(RenderCli, TheSummaryCameraRepeatsTheSameImage) {
  TempDir dir;
  const std::string scene = writeScene(dir, "land.lsvdag", landscape());
  const std::vector<std::vector<std::string>> options = {
      {}, {"--ortho"}, {"--up", "z"}, {"--up", "x", "--ortho", "--samples", "2"}};
  for (const std::vector<std::string>& extra : options) {
    const std::string first = dir.file("first.png"), again = dir.file("again.png");
    std::vector<std::string> args = {scene, "-o", first, "-f", "--width", "72", "--height", "40"};
    args.insert(args.end(), extra.begin(), extra.end());
    AppRun r = runApp(kRender, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::vector<std::string> repeat = {scene, "-o", again, "-f", "--width", "72", "--height", "40"};
    const std::vector<std::string> camera = summaryCamera(r.out);
    ASSERT_GE(camera.size(), 9u) << r.out;
    repeat.insert(repeat.end(), camera.begin(), camera.end());
    AppRun r2 = runApp(kRender, repeat);
    ASSERT_EQ(r2.exitCode, 0) << r2.err;
    EXPECT_EQ(readBytes(again), readBytes(first)) << r.out;
  }
}

TEST(RenderCli, UpAxisZOrXOfATurnedSceneGivesTheImageOfUpY) {
  TempDir dir;
  const std::vector<Voxel> land = landscape();
  const std::string upright = writeScene(dir, "y.lsvdag", land);
  const std::string yImage = dir.file("y.png");
  ASSERT_EQ(
      runApp(kRender, {upright, "-o", yImage, "-f", "--width", "96", "--height", "64"}).exitCode,
      0);
  const Image reference = readPng(yImage);
  for (const char* up : {"z", "x"}) {
    SCOPED_TRACE(std::string("--up ") + up);
    const std::string scene = writeScene(dir, std::string(up) + ".lsvdag", turned(land, up[0]));
    for (bool ortho : {false, true}) {
      const std::string out = dir.file(std::string(up) + (ortho ? "o" : "p") + ".png");
      std::vector<std::string> args = {scene,      "-o", out,    "--width", "96",
                                       "--height", "64", "--up", up};
      if (ortho) args.push_back("--ortho");
      AppRun r = runApp(kRender, args);
      ASSERT_EQ(r.exitCode, 0) << r.err;
      Image want = reference;
      if (ortho) {
        const std::string o = dir.file("yo.png");
        ASSERT_EQ(
            runApp(kRender, {upright, "-o", o, "-f", "--width", "96", "--height", "64", "--ortho"})
                .exitCode,
            0);
        want = readPng(o);
      }
      // The same picture, pixel for pixel.
      const Image img = readPng(out);
      EXPECT_EQ(differingPixels(img, want), 0) << "ortho " << ortho;
    }
    // Without --up the turned scene is seen from elsewhere: a different picture.
    const std::string plain = dir.file(std::string(up) + "-plain.png");
    ASSERT_EQ(
        runApp(kRender, {scene, "-o", plain, "-f", "--width", "96", "--height", "64"}).exitCode, 0);
    EXPECT_GT(differingPixels(readPng(plain), reference), 96 * 64 / 10);
  }
}

TEST(RenderCli, OrthoShowsAFrontFaceAsAnExactRectangleAtAnyDistance) {
  TempDir dir;
  const std::string scene = writeScene(dir, "block.lsvdag", box(kBlockLo, kBlockHi));
  // Looking along -z at the block's front face, x in [11, 13), y in [21, 23):
  // 64 pixels over 4 world units, so 16 pixels a unit and the face 32 x 32
  // pixels, from pixel (16, 8), whatever the eye's distance.
  std::string first;
  for (const char* z : {"34", "40", "90"}) {
    const std::string out = dir.file(std::string("o") + z + ".png");
    AppRun r = runApp(
        kRender,
        {scene,           "-o", out,  "-f", "-q",       "--width", "64", "--height", "48",
         "--eye",         "12", "22", z,    "--target", "12",      "22", "32",       "--ortho",
         "--ortho-width", "4"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Image img = readPng(out);
    ASSERT_EQ(img.width, 64);
    const Rgb face = img.at(32, 24);
    ASSERT_NE(face, kBackground);
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const bool inside = x >= 16 && x < 48 && y >= 8 && y < 40;
        EXPECT_EQ(img.at(x, y), inside ? face : kBackground) << "z " << z << ": " << x << "," << y;
      }
    }
    if (first.empty()) first = readBytes(out);
    EXPECT_EQ(readBytes(out), first) << "z " << z;
  }
  // A pinhole at the same places sees the face smaller the farther it is.
  int previous = 64 * 48;
  for (const char* z : {"36", "40", "90"}) {
    const std::string out = dir.file(std::string("p") + z + ".png");
    ASSERT_EQ(runApp(kRender, {scene, "-o", out, "-f", "-q", "--width", "64", "--height", "48",
                               "--eye", "12", "22", z, "--target", "12", "22", "32"})
                  .exitCode,
              0);
    const int shaded = shadedBounds(readPng(out)).count;
    EXPECT_LT(shaded, previous) << "z " << z;
    previous = shaded;
  }
}

TEST(RenderCli, SamplesAverageEdgePixelsAndKeepFlatInteriors) {
  TempDir dir;
  const std::string scene = writeScene(dir, "block.lsvdag", box(kBlockLo, kBlockHi));
  const std::string one = dir.file("one.png"), four = dir.file("four.png");
  ASSERT_EQ(render(scene, one, kFront).exitCode, 0);
  AppRun r = render(scene, four, kFront, {"--samples", "4", "--stats"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "rays " + std::to_string(16 * 64 * 48) + " ")) << r.out;
  const Image a = readPng(one), img = readPng(four);
  const Rgb front = a.at(32, 24);
  ASSERT_NE(front, kBackground);
  // Whether the ray through the image point (px, py) meets the block.
  auto meets = [&](double px, double py) {
    Camera c = kFront;
    // Camera::direction() takes pixel indices and adds 0.5.
    const V3 d = c.direction(0, 0);
    const V3 dx = c.direction(1, 0), dy = c.direction(0, 1);
    V3 at{};
    for (int k = 0; k < 3; ++k)
      at[k] = d[k] + (px - 0.5) * (dx[k] - d[k]) + (py - 0.5) * (dy[k] - d[k]);
    return rayMeetsBox(c.eye, at, worldBox(kBlockLo, kBlockHi, 0));
  };
  int mixed = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      int corners = 0;
      for (int k = 0; k < 4; ++k)
        corners +=
            meets(x + (k & 1) + (k & 1 ? -1e-3 : 1e-3), y + (k >> 1) + (k >> 1 ? -1e-3 : 1e-3));
      const Rgb c = img.at(x, y);
      if (corners == 4) {
        EXPECT_EQ(c, front) << x << "," << y;
      } else if (corners == 0) {
        EXPECT_EQ(c, kBackground) << x << "," << y;
      } else {
        // A mix of k of 16 samples on the face and the rest on the background.
        bool isMix = false;
        for (int k = 0; k <= 16 && !isMix; ++k) {
          Rgb m{};
          for (int ch = 0; ch < 3; ++ch)
            m[ch] = static_cast<uint8_t>(
                std::lround((k * front[ch] + (16 - k) * kBackground[ch]) / 16.0));
          isMix = near(c, m);
        }
        EXPECT_TRUE(isMix) << x << "," << y << " " << rgbText(c);
        mixed += c != front && c != kBackground;
      }
    }
  }
  EXPECT_GT(mixed, 40);  // the outline: about 4 x 30 pixels
  // One sample is the pixel centre: --samples 1 is the plain picture.
  const std::string s1 = dir.file("s1.png");
  ASSERT_EQ(render(scene, s1, kFront, {"--samples", "1"}).exitCode, 0);
  EXPECT_EQ(readBytes(s1), readBytes(one));
}

TEST(RenderCli, ColorNormalShowsTheEntryFaceNormal) {
  TempDir dir;
  const std::string scene = writeScene(dir, "block.lsvdag", box(kBlockLo, kBlockHi));
  const struct {
    Camera cam;
    Rgb colour;
  } views[] = {{kFront, {128, 128, 255}},
               {{{20.0, 22.07, 32.03}, {12.0, 22.07, 32.03}, 40, 64, 48}, {255, 128, 128}},
               {{{4.0, 22.07, 32.03}, {12.0, 22.07, 32.03}, 40, 64, 48}, {0, 128, 128}},
               {{{12.03, 15.0, 32.07}, {12.03, 22.0, 32.07}, 40, 64, 48}, {128, 0, 128}},
               {{{12.03, 29.0, 32.07}, {12.03, 22.0, 32.07}, 40, 64, 48}, {128, 255, 128}}};
  for (const auto& v : views) {
    const std::string out = dir.file("n.png");
    AppRun r = render(scene, out, v.cam, {"--color", "normal"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Image img = readPng(out);
    EXPECT_EQ(img.at(32, 24), v.colour) << rgbText(img.at(32, 24));
    EXPECT_EQ(img.at(0, 0), kBackground);
  }
}

TEST(RenderCli, ColorHeightRampsAlongTheUpAxis) {
  TempDir dir;
  // Straight down onto the landscape, ortho: only top faces show, one colour
  // per height. The occupied box spans y in [0, 11); a top face of cells at
  // y = c has t = (c + 0.5) / 11: the floor c = 1, the pyramid's steps 2..5,
  // the pillar 10.
  const std::vector<double> cells = {1, 2, 3, 4, 5, 10};
  const double lit = intensity(1, 1);
  std::vector<Rgb> expected = {kBackground};
  for (double c : cells) expected.push_back(to8(rampAt((c + 0.5) / 11), lit));
  const std::vector<Voxel> land = landscape();
  struct View {
    char up;
    std::vector<std::string> camera;
  };
  // In voxels the scene's centre is (8, 8, 8): world (12, 22, 32); for --up z
  // the turned scene is seen from +z, for --up x from +x.
  const View views[] = {{'y', {"--eye", "12", "26", "32", "--target", "12", "22", "32"}},
                        {'z', {"--eye", "12", "22", "36", "--target", "12", "22", "32"}},
                        {'x', {"--eye", "16", "22", "32", "--target", "12", "22", "32"}}};
  for (const View& v : views) {
    SCOPED_TRACE(std::string("--up ") + v.up);
    const std::string scene =
        writeScene(dir, std::string(1, v.up) + ".lsvdag", v.up == 'y' ? land : turned(land, v.up));
    const std::string out = dir.file("h.png");
    std::vector<std::string> args = {scene,
                                     "-o",
                                     out,
                                     "-q",
                                     "-f",
                                     "--width",
                                     "80",
                                     "--height",
                                     "80",
                                     "--ortho",
                                     "--ortho-width",
                                     "5",
                                     "--color",
                                     "height",
                                     "--up",
                                     std::string(1, v.up)};
    args.insert(args.end(), v.camera.begin(), v.camera.end());
    AppRun r = runApp(kRender, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Image img = readPng(out);
    std::vector<Rgb> seen;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if (std::find(seen.begin(), seen.end(), img.at(x, y)) == seen.end())
          seen.push_back(img.at(x, y));
    EXPECT_EQ(seen.size(), expected.size());
    for (const Rgb& c : seen) {
      EXPECT_TRUE(std::any_of(expected.begin(), expected.end(), [&](const Rgb& e) {
        return near(c, e);
      })) << rgbText(c);
    }
    // Low is blue, high is red.
    EXPECT_GT(expected[1][2], expected[1][0]);
    EXPECT_GT(expected.back()[0], expected.back()[2]);
  }
}

TEST(RenderCli, ColorRefcountTellsASharedSubtreeFromAnUnsharedOne) {
  TempDir dir;
  // Three height-3 cubes (8^3 voxels) in the front half of the scene: P at
  // corners (0, 0, 8) and (8, 0, 8), the same voxels, so one node referenced
  // twice; Q at (0, 8, 8), unlike any other, referenced once.
  std::vector<Voxel> v;
  for (const Voxel& p : box({1, 1, 9}, {7, 7, 15})) v.push_back(p);
  for (const Voxel& p : box({9, 1, 9}, {15, 7, 15})) v.push_back(p);
  for (const Voxel& p : box({1, 9, 9}, {7, 15, 14})) v.push_back(p);
  const std::string scene = writeScene(dir, "shared.lsvdag", v);
  // Ortho along -z over the whole scene: 64 pixels over 5 units, 48 over 3.75.
  const std::vector<std::string> camera = {
      "--width", "64", "--height", "48",      "--eye",         "12", "22", "40", "--target",
      "12",      "22", "32",       "--ortho", "--ortho-width", "5"};
  const std::string out = dir.file("r.png");
  std::vector<std::string> args = {scene, "-o", out, "--color", "refcount", "--refcount-height",
                                   "3",   "-f"};
  args.insert(args.end(), camera.begin(), camera.end());
  AppRun r = runApp(kRender, args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "--color refcount --refcount-height 3")) << r.out;
  const Image img = readPng(out);
  // Pixel (19, 36) shows P's first copy, (44, 36) its second, (19, 11) Q.
  const Rgb p1 = img.at(19, 36), p2 = img.at(44, 36), q = img.at(19, 11);
  const double lit = intensity(2, 1);
  // Counts 2 and 1 of the largest 2: t = ln 2 / ln 2 = 1 for P (the ramp at
  // 0, blue), t = 0 for Q (the ramp at 1, red).
  EXPECT_TRUE(near(p1, to8(rampAt(0), lit))) << rgbText(p1);
  EXPECT_EQ(p2, p1);
  EXPECT_TRUE(near(q, to8(rampAt(1), lit))) << rgbText(q);
  EXPECT_NE(q, p1);
  // At the root's height every hit has the one count 1: all red.
  args[6] = "4";
  r = runApp(kRender, args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Image root = readPng(out);
  EXPECT_EQ(root.at(19, 36), root.at(19, 11));
  EXPECT_TRUE(near(root.at(19, 36), to8(rampAt(1), lit)));
  // The default height is max(2, lod + 1).
  args.resize(5);
  args.push_back("-f");
  args.insert(args.end(), camera.begin(), camera.end());
  r = runApp(kRender, args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "--refcount-height 2")) << r.out;
  args.push_back("--lod");
  args.push_back("2");
  r = runApp(kRender, args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "--refcount-height 3")) << r.out;
}

// The golden scene: a floor, a pillar and a stepped pyramid.
std::vector<Voxel> goldenVoxels() {
  std::vector<Voxel> v = box({0, 0, 0}, {16, 2, 16});
  for (const Voxel& p : box({2, 2, 2}, {5, 11, 5})) v.push_back(p);
  for (uint32_t s = 0; s < 4; ++s)
    for (const Voxel& p : box({7 + s, 2 + s, 7 + s}, {15 - s, 3 + s, 15 - s})) v.push_back(p);
  return v;
}

TEST(RenderCli, ShadowsDarkenOnlyWhatTheLightCannotSee) {
  TempDir dir;
  const std::string scene = writeScene(dir, "golden.lsvdag", goldenVoxels());
  // From the side the shadows fall to (-x, -z of the pillar and the pyramid:
  // the light comes from +x, +y, +z).
  const Camera cam = {{7.5, 25.0, 27.5}, {12.0, 20.5, 32.0}, 50, 64, 48};
  const std::string lit = dir.file("lit.png"), shadowed = dir.file("shadowed.png");
  ASSERT_EQ(render(scene, lit, cam).exitCode, 0);
  AppRun r = render(scene, shadowed, cam, {"--shadows", "--stats"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Image a = readPng(lit), b = readPng(shadowed);
  int darker = 0, lighter = 0;
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      const Rgb p = a.at(x, y), q = b.at(x, y);
      if (p == q) continue;
      // In shadow: the ambient share of the same colour, darker on every channel.
      const bool dark = q[0] < p[0] && q[1] < p[1] && q[2] < p[2];
      darker += dark;
      lighter += !dark;
    }
  }
  EXPECT_GT(darker, 40) << "the pillar and the pyramid cast shadows on the floor";
  EXPECT_EQ(lighter, 0);
  // The shadow rays are counted: more rays than pixels.
  EXPECT_TRUE(has(r.out, "rays ")) << r.out;
  EXPECT_FALSE(has(r.out, "rays 3072 ")) << r.out;
}

#if LSVDAG_RENDER_HAS_GPU

// --gpu casts the same rays through the compute shaders: the same file,
// byte for byte, for every node encoding (under the sanitizers, where each
// render is slow, the first and the last) and colour mode, with shadows,
// levels of detail per pixel, supersampling and --compare.
TEST(RenderCli, GpuWritesTheSamePictureAsTheCpu) {
  TempDir dir;
  Dag dag = buildFromVoxels(kLevels, goldenVoxels());
  dag.transform.origin = {kOrigin[0], kOrigin[1], kOrigin[2]};
  dag.transform.voxelSize = kVoxel;
  const Camera cam = {{15.3, 24.0, 36.8}, {12.0, 21.0, 32.0}, 45, 64, 48};
  const std::vector<std::vector<std::string>> variants = {
      {},
      {"--shadows"},
      {"--pixel-lod", "--color", "height"},
      {"--color", "refcount", "--shadows", "--samples", "3"},
      {"--color", "normal", "--lod", "1"},
      {"--ortho", "--pixel-lod", "--shadows"}};
  int encodings = 0;
  for (NodeEncoding e : kNodeEncodings) {
    if (kSanitized && e != NodeEncoding::kSvdag && e != NodeEncoding::kSymmetricCross) continue;
    WriteOptions w;
    w.encoding = e;
    const std::string scene = dir.file(std::string(encodingName(e)) + ".lsvdag");
    ASSERT_TRUE(writeFile(scene, dag, {}, w).isOk());
    for (const std::vector<std::string>& extra : variants) {
      const std::string cpu = dir.file("cpu.png"), gpu = dir.file("gpu.png");
      ASSERT_EQ(render(scene, cpu, cam, extra).exitCode, 0);
      std::vector<std::string> on = extra;
      on.push_back("--gpu");
      const AppRun r = render(scene, gpu, cam, on);
      ASSERT_EQ(r.exitCode, 0) << r.err;
      EXPECT_EQ(readBytes(gpu), readBytes(cpu)) << encodingName(e) << " " << extra.size();
    }
    if (e == NodeEncoding::kSvdag) {
      // The golden picture itself.
      const std::string gpu = dir.file("golden-gpu.png");
      ASSERT_EQ(render(scene, gpu, cam, {"--gpu"}).exitCode, 0);
      EXPECT_EQ(readBytes(gpu), readBytes(kGoldenPng));
    }
    ++encodings;
  }
  EXPECT_EQ(encodings, kSanitized ? 2 : 5);
  // --compare on the GPU: a scene without the pillar.
  std::vector<Voxel> less;
  for (const Voxel& v : goldenVoxels())
    if (!(v[0] >= 2 && v[0] < 5 && v[2] >= 2 && v[2] < 5 && v[1] >= 2)) less.push_back(v);
  const std::string a = writeScene(dir, "a.lsvdag", goldenVoxels());
  const std::string b = writeScene(dir, "b.lsvdag", less);
  const std::string cpu = dir.file("cmp-cpu.png"), gpu = dir.file("cmp-gpu.png");
  ASSERT_EQ(render(a, cpu, cam, {"--compare", b}).exitCode, 0);
  ASSERT_EQ(render(a, gpu, cam, {"--compare", b, "--gpu"}).exitCode, 0);
  EXPECT_EQ(readBytes(gpu), readBytes(cpu));
}

TEST(RenderCli, GpuOptionsAreCheckedAndAMissingDriverIsAClearError) {
  TempDir dir;
  const std::string scene = writeScene(dir, "block.lsvdag", box(kBlockLo, kBlockHi));
  const std::string out = dir.file("x.png");
  const Camera cam = {{16.0, 25.0, 37.0}, {12.0, 22.0, 32.0}, 50, 32, 24};
  AppRun r = render(scene, out, cam, {"--gpu-device", "0"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--gpu-device needs --gpu")) << r.err;
  EXPECT_FALSE(fileExists(out));
  r = render(scene, out, cam, {"--gpu", "--gpu-device", "99"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--gpu-device 99: there are")) << r.err;
  EXPECT_FALSE(fileExists(out));
  r = runApp(kRender, {"--gpu-list"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "0: ")) << r.out;
  // No Vulkan driver: the loader finds no implementation.
  RunLimits none;
  none.environment = {"VK_ICD_FILENAMES=" + dir.file("none.json"),
                      "VK_DRIVER_FILES=" + dir.file("none.json")};
  r = runApp(kRender, {scene, "-o", out, "-q", "--gpu"}, none);
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(has(r.err, "no Vulkan")) << r.err;
  EXPECT_FALSE(fileExists(out));
}
#endif

TEST(RenderCli, InterruptStopsTheRenderAndLeavesNoFile) {
  for (int sig : {SIGINT, SIGTERM}) {
    TempDir dir, logs;
    const std::string scene = writeScene(logs, "block.lsvdag", box(kBlockLo, kBlockHi));
    const std::string out = dir.file("big.png"), errPath = logs.file("err.txt");
    // A billion rays on one thread: far longer than the wait below.
    const std::vector<std::string> args = {kRender,    scene,  "-o",        out, "--width", "4000",
                                           "--height", "4000", "--samples", "8", "-j",      "1"};
    const pid_t pid = fork();
    if (pid == 0) {
      const int fd = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      dup2(fd, STDERR_FILENO);
      std::vector<char*> argv;
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(kRender.c_str(), argv.data());
      _exit(127);
    }
    usleep(500 * 1000);
    kill(pid, sig);
    int status = 0;
    for (int i = 0; i < 300 && waitpid(pid, &status, WNOHANG) == 0; ++i) usleep(100 * 1000);
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL() << "still rendering 30 s after the signal";
    }
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 130);
    EXPECT_TRUE(has(readBytes(errPath), "lsvdag-render: interrupted")) << readBytes(errPath);
    EXPECT_TRUE(listDir(dir.path()).empty()) << "left: " << listDir(dir.path()).front();
  }
}

}  // namespace
}  // namespace lsvdag::testing
