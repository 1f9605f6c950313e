// lsvdag-render: a picture of a scene by ray casting, written as PNG; with
// --compare, the pixels where two scenes differ are drawn red. A .lsvdag file
// is mapped; a mesh, .vdb or .svdag input is built in memory first.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "app_support.h"
#include "camera.h"
#include "caster.h"
#include "core/file_io.h"
#include "core/text.h"
#include "input_options.h"
#include "lsvdag/format.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/view.h"
#include "png_writer.h"

namespace {

using namespace lsvdag;
using namespace render;  // NOLINT: this tool's camera and PNG writer
using Clock = std::chrono::steady_clock;

constexpr int kMaxImageSide = 16384;
constexpr int kMaxSamples = 16;
constexpr size_t kRaysPerBatch = size_t{1} << 18;
// From the target towards the default eye, in the up frame (right, up, front).
constexpr V3 kDefaultViewDirection = {0.55, 0.45, 1.0};
// Towards the light, in the up frame.
constexpr V3 kLightDirection = {0.3, 1.0, 0.5};
constexpr double kAmbient = 0.2;
constexpr double kBaseColour[3] = {0.86, 0.80, 0.72};
// Tint of the faces whose normal is along the up frame's right, up and front axis.
constexpr double kFaceTint[3][3] = {{1.00, 0.90, 0.82}, {1.00, 1.00, 1.00}, {0.86, 0.93, 1.00}};
constexpr uint8_t kBackground[3] = {236, 239, 244};
// The ramp of --color height (low to high) and --color refcount (most
// shared to least): blue, cyan, green, yellow, red at 0, 1/4, 1/2, 3/4, 1.
constexpr double kRamp[5][3] = {{0.17, 0.32, 0.76},
                                {0.15, 0.70, 0.80},
                                {0.35, 0.75, 0.30},
                                {0.95, 0.85, 0.25},
                                {0.85, 0.25, 0.15}};

// splitmix64's finaliser: the jitter of a sample from its index in the image.
uint64_t mix64(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::string vecText(const V3& v) {
  return detail::formatNumber(v[0]) + " " + detail::formatNumber(v[1]) + " " +
         detail::formatNumber(v[2]);
}

bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

bool endsWithPng(const std::string& path) {
  if (path.size() < 4) return false;
  std::string tail = path.substr(path.size() - 4);
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == ".png";
}

using app::usage;

uint8_t to8(double v) { return static_cast<uint8_t>(std::lround(255.0 * std::clamp(v, 0.0, 1.0))); }

enum class ColorMode { kShade, kNormal, kHeight, kRefcount };

bool parseColorMode(const std::string& name, ColorMode* mode) {
  static const std::pair<const char*, ColorMode> kModes[] = {{"shade", ColorMode::kShade},
                                                             {"normal", ColorMode::kNormal},
                                                             {"height", ColorMode::kHeight},
                                                             {"refcount", ColorMode::kRefcount}};
  for (const auto& [n, m] : kModes) {
    if (name == n) {
      *mode = m;
      return true;
    }
  }
  return false;
}

// kRamp at t in [0, 1], linear between its stops.
void ramp(double t, double* rgb) {
  const double x = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(x));
  const double f = x - i;
  for (int c = 0; c < 3; ++c) rgb[c] = kRamp[i][c] + f * (kRamp[i + 1][c] - kRamp[i][c]);
}

// The colour of a hit, in [0, 1] per channel (see --help, "Colours").
struct Shader {
  ColorMode mode = ColorMode::kShade;
  UpFrame frame;
  V3 light;                           // unit, world, towards the light
  double heightLo = 0, heightHi = 1;  // --color height: voxel coordinates along the up axis
  const std::vector<NodeCount>* counts = nullptr;  // --color refcount, sorted by node
  double logMaxCount = 0;

  uint64_t countOf(uint64_t node) const {
    const auto it = std::lower_bound(counts->begin(), counts->end(), node,
                                     [](const NodeCount& c, uint64_t n) { return c.node < n; });
    return it != counts->end() && it->node == node ? it->count : 0;
  }

  // Lambert with one directional light plus ambient (ambient only where the
  // hit is in shadow); changed pixels are red with the same intensity ramp
  // and green = blue = 0.
  void colour(const RayHit& hit, bool changed, double* rgb) const {
    int axis = -1;
    for (int a = 0; a < 3; ++a)
      if (hit.normal[a] != 0) axis = a;
    double intensity = kAmbient;
    if (axis >= 0 && !hit.shadowed)
      intensity += (1.0 - kAmbient) * std::max(0.0, hit.normal[axis] * light[axis]);
    if (changed) {
      rgb[0] = 0.35 + 0.65 * intensity;
      rgb[1] = rgb[2] = 0;
      return;
    }
    switch (mode) {
      case ColorMode::kShade:
        for (int c = 0; c < 3; ++c)
          rgb[c] =
              kBaseColour[c] * (axis >= 0 ? kFaceTint[frame.roleOf(axis)][c] : 1.0) * intensity;
        return;
      case ColorMode::kNormal:
        for (int c = 0; c < 3; ++c) rgb[c] = 0.5 + 0.5 * hit.normal[c];
        return;
      case ColorMode::kHeight: {
        const double side = static_cast<double>(uint64_t{1} << hit.lod);
        const double at = (hit.cell[frame.upAxis] + 0.5) * side;
        ramp(heightHi > heightLo ? (at - heightLo) / (heightHi - heightLo) : 0.5, rgb);
        break;
      }
      case ColorMode::kRefcount: {
        const uint64_t n = hit.node == kNoNode ? 0 : countOf(hit.node);
        if (n == 0) {  // not a node of the counted height: cannot happen on a sound file
          rgb[0] = rgb[1] = rgb[2] = 0.5;
          break;
        }
        ramp(logMaxCount > 0 ? 1.0 - std::log(static_cast<double>(n)) / logMaxCount : 1.0, rgb);
        break;
      }
    }
    for (int c = 0; c < 3; ++c) rgb[c] *= intensity;
  }
};

bool sameHit(const RayHit& a, const RayHit& b) {
  if (a.hit != b.hit) return false;
  return !a.hit || a.cell == b.cell;
}

struct Options {
  std::string input, output, compare;
  int width = 800, height = 600, lod = 0, threads = 0;
  std::vector<double> eye, target;
  double fov = 40.0;
  std::string up = "y", color = "shade";
  bool ortho = false;
  double orthoWidth = 0;  // 0: the default framing's
  int samples = 1;
  int refcountHeight = -1;  // -1: max(2, lod + 1)
  bool stats = false, quiet = false, force = false;
  bool shadows = false, pixelLod = false;
  bool gpu = false;
  int gpuDevice = -1;
  app::InputOptions in;  // how a mesh or .vdb input is built
};

// A scene to cast rays in: a .lsvdag file mapped, or a mesh, .vdb or .svdag
// input built in memory and encoded.
struct Scene {
  std::optional<DagView> view;
  int levels = 0;
};

// Reads the scene at `path`; a --lod past its levels is a usage error
// (`usageError` is set to the message).
Result<Scene> openScene(const std::string& path, const Options& o, std::string& usageError) {
  Scene scene;
  auto lodFits = [&](int levels) {
    if (o.lod <= levels) return true;
    usageError = app::lodExceeds(o.lod, levels, path);
    return false;
  };
  if (!app::builtInMemory(path)) {
    LSVDAG_ASSIGN_OR_RETURN(FileInfo info, readFileInfo(path));
    scene.levels = info.levels;
    if (!lodFits(info.levels)) return scene;
    LSVDAG_ASSIGN_OR_RETURN(DagView view, DagView::openFile(path, ViewOptions{o.lod}));
    scene.view.emplace(std::move(view));
    return scene;
  }
  app::ProgressBar bar(!o.quiet);
  Result<io::Scene> built = app::readInput(path, o.in, o.threads, bar);
  bar.finish();
  if (!built) return built.status();
  if (!o.quiet) {
    for (const std::string& note : built->notes)
      std::cerr << "lsvdag-render: note: " << note << "\n";
  }
  scene.levels = built->dag.levels;
  if (!lodFits(scene.levels)) return scene;
  Result<std::vector<uint8_t>> bytes = encodeFile(built->dag, built->metadata);
  if (!bytes) return Status(bytes.status().code(), path + ": " + bytes.status().message());
  built->dag = Dag{};  // the view holds the encoded words
  LSVDAG_ASSIGN_OR_RETURN(DagView view,
                          DagView::fromEncoded(std::move(bytes).value(), ViewOptions{o.lod}, path));
  scene.view.emplace(std::move(view));
  return scene;
}

const char* kDescription =
    "Renders a .lsvdag scene to an 8-bit RGB PNG by casting rays through the DAG (all cores\n"
    "by default). A mesh (.obj .ply .stl .drc .gltf .glb, with --levels), a .vdb or a\n"
    "paper tool's .svdag, .esvdag or .ssvdag file is built in memory first, with the input\n"
    "options (which apply to --compare B as well); any other name is read as .lsvdag.\n"
    "\n"
    "Camera: a pinhole at --eye looking at --target (world coordinates, the scene's grid\n"
    "transform applies), --fov the vertical field of view in degrees; the image's up is the\n"
    "world axis of --up (default y; the front axis when looking along it). In the frame of\n"
    "--up, (right, up, front) is (+x, +y, +z) for y, (+x, +z, -y) for z and (-y, +x, +z)\n"
    "for x. Pixel (x, y), x to the right and y down, is the square [x, x + 1) x [y, y + 1);\n"
    "the ray through the point (px, py) of the image has direction\n"
    "forward + sx * right + sy * up with sx = (2 px / width - 1) tan(fov / 2) width / height\n"
    "and sy = (1 - 2 py / height) tan(fov / 2). One sample per pixel is its centre\n"
    "(x + 0.5, y + 0.5); --samples N (N > 1) casts N x N rays, one in each of the N x N\n"
    "squares [x + i / N, x + (i + 1) / N) x [y + j / N, y + (j + 1) / N), i, j in 0..N-1, at\n"
    "a point of the square jittered by a hash of the sample's index in the image (stratified:\n"
    "no regular pattern to beat against the voxel grid, and the same on every run), and\n"
    "averages their colours.\n"
    "--ortho: parallel rays, direction forward, from eye + sx * right + sy * up with\n"
    "sx = (2 px / width - 1) W / 2 and sy = (1 - 2 py / height) W height / (2 width), W the\n"
    "view's width in world units (--ortho-width; by default the width at which the occupied\n"
    "box's projection, about the view's centre, fills 95% of the view); nothing behind the\n"
    "eye's plane is seen.\n"
    "\n"
    "Default camera: the occupied box (the tight box of the solid cells at --lod) is seen\n"
    "from the direction 0.55 right + 0.45 up + 1 front of the --up frame (front, right and\n"
    "above, orbiting the up axis). Perspective: the eye is placed, on that line of sight,\n"
    "where the box's corners fill 95% of the view along one dimension and are centred along\n"
    "both, and the target is the point of the axis at the depth of the box's centre. Ortho:\n"
    "the target is the box's centre. A given --eye or --target replaces its default: the\n"
    "default target is then the box's centre, and the default eye lies from the target in\n"
    "the default direction, at the distance where the corners fill at most 95% of the\n"
    "perspective view. The summary line prints the camera used, so a view can be repeated.\n"
    "\n"
    "Colours (--color): shade (default), Lambert of the face of the first solid cell a ray\n"
    "meets, lit by one directional light from 0.3 right + 1 up + 0.5 front plus 20%\n"
    "ambient, faces tinted by their axis (right warm, front cool); normal, unlit\n"
    "0.5 + 0.5 * n per channel for the entry face's outward normal n along x, y, z (grey\n"
    "when a ray starts inside a cell); height, the ramp blue, cyan, green, yellow, red over\n"
    "the occupied box's extent along the up axis at the hit cell's centre, lit as shade;\n"
    "refcount, the same ramp by the effective reference count c of the hit cell's ancestor\n"
    "node of height --refcount-height H (default max(2, lod + 1)): the number of times that\n"
    "subtree occurs in the scene, as the lossy pass counts it. t = ln c / ln cmax, cmax the\n"
    "largest count among the nodes of height H, and the colour is the ramp at 1 - t: red\n"
    "for a subtree that occurs once, blue for the most shared; lit as shade. Pixels that\n"
    "hit nothing have the background colour (236, 239, 244). The output is a pure function\n"
    "of the inputs and the options.\n"
    "\n"
    "--shadows: each hit casts one shadow ray towards the light, from the hit point moved\n"
    "2^(lod - 8) voxels off the entered face, at the hit's level of detail; a hit whose\n"
    "shadow ray meets a solid cell gets the ambient light only.\n"
    "--pixel-lod: a level of detail per ray, by distance: a ray stops descending at the\n"
    "first cell no larger than the footprint of its sample (a pixel divided by --samples)\n"
    "where it enters the cell, never finer than --lod: tan(fov / 2) * 2 / height of the\n"
    "distance along the view axis in perspective, the ortho width / width with --ortho.\n"
    "Distant parts read fewer nodes; --color height colours such a cell at its centre.\n"
    "\n"
    "--gpu: the rays are cast by the library's compute shaders (lsvdag::gpu) through\n"
    "Vulkan, on the first GPU or, without one, on a software driver (Mesa's lavapipe);\n"
    "--gpu-device N picks another (--gpu-list lists them). The hits are those of the CPU\n"
    "walk, so the picture is the same file, byte for byte. Without a Vulkan driver it\n"
    "fails with exit 1 and says what to install.\n"
    "\n"
    "--compare B: the same rays are cast in B, in the voxel coordinates of FILE (the levels\n"
    "must be equal). A ray is changed when one scene is hit and the other not, or both are\n"
    "hit in different cells; changed rays are red (green = blue = 0, shaded by the nearer\n"
    "hit), the others are coloured from FILE; a pixel counts as changed when any of its\n"
    "rays is.\n"
    "\n"
    "A progress bar of the rows rendered is drawn on a terminal (not with -q, not when\n"
    "stderr is piped). Exit status: 0 written, 1 a file could not be read or written or the\n"
    "levels differ, 2 usage error, 130 interrupted (Ctrl-C). On failure no file is left at\n"
    "the output path.";

}  // namespace

static int mainBody(int argc, char** argv) {
  const std::string program = "lsvdag-render";
  CLI::App app{kDescription, program};
  Options o;
  app.add_option("file", o.input, "The scene: .lsvdag, or a mesh, .vdb, .svdag, .esvdag or .ssvdag")
      ->required();
  app.add_option("-o,--output", o.output, "Output .png (written via a temporary file)")->required();
  app.add_flag("-f,--force", o.force,
               "Overwrite an existing output. Without it an existing file is kept and nothing "
               "is done (exit 2). The new picture replaces the old atomically and keeps its "
               "permissions; a symbolic link is followed");
  app.add_option("--width", o.width, "Image width in pixels (default 800)")
      ->check(CLI::Range(1, kMaxImageSide));
  app.add_option("--height", o.height, "Image height in pixels (default 600)")
      ->check(CLI::Range(1, kMaxImageSide));
  app.add_option("--eye", o.eye, "Camera position x y z in world coordinates")->expected(3);
  app.add_option("--target", o.target, "Point looked at, x y z in world coordinates")->expected(3);
  app.add_option("--up", o.up, "World up axis of the camera: x, y or z (default y)");
  app.add_option("--fov", o.fov,
                 "Vertical field of view in degrees, in (0, 180) (default 40; with\n"
                 "--ortho it sets only the default eye's distance)");
  app.add_flag("--ortho", o.ortho, "Orthographic projection: parallel rays (see above)");
  app.add_option("--ortho-width", o.orthoWidth,
                 "With --ortho: the view's width in world units (default: framed, see above)");
  app.add_option("--samples", o.samples,
                 "N x N rays per pixel, stratified and jittered, colours averaged, N in 1..16 "
                 "(default 1)");
  app.add_option("--color", o.color, "Colours: shade, normal, height or refcount (see above)");
  app.add_option("--refcount-height", o.refcountHeight,
                 "With --color refcount: the height H of the nodes counted, in\n"
                 "max(2, lod + 1)..levels (default the lowest, max(2, lod + 1))");
  app.add_option("--lod", o.lod,
                 "Level of detail H in 0..levels: cells of 2^H voxels a side, solid when any\n"
                 "voxel inside is; only the part of the file these need is read (default 0)")
      ->check(CLI::Range(0, kMaxLevels));
  app.add_option("--compare", o.compare,
                 "Another scene of the same levels: pixels whose first hit differs\n"
                 "are red (see above)");
  app.add_option("-j,--threads", o.threads,
                 "Threads for ray casting and for building a mesh or .vdb input (default 0: "
                 "all cores)")
      ->check(CLI::Range(0, 4096));
  app::addInputOptions(app, o.in);
  app.add_flag("--shadows", o.shadows,
               "One shadow ray per hit towards the light; hits in shadow get ambient only");
  app.add_flag("--pixel-lod", o.pixelLod,
               "A level of detail per ray: stop at cells no larger than the sample's footprint "
               "(see above)");
  app.add_flag("--gpu", o.gpu, "Cast the rays on a GPU through Vulkan (same picture; see above)");
  app.add_option("--gpu-device", o.gpuDevice,
                 "With --gpu: the device's index in --gpu-list (default: the first GPU, else the "
                 "software one)")
      ->check(CLI::Range(0, 1023));
  app.add_flag("--gpu-list", "List the Vulkan devices --gpu can use, with their index, and exit");
  app.add_flag("--stats", o.stats, "Print the rays cast, seconds and rays/s (even with -q)");
  app.add_flag("-q,--quiet", o.quiet, "No summary line, no progress bar");
  app.set_version_flag("--version", app::versionLine(program));
  // --gpu-list needs no scene: answered before the required options are checked.
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--gpu-list") == 0) return listGpus(program);
  }
  if (int rc = app::parseCommandLine(app, argc, argv); rc >= 0) return rc;
  if (int rc = app::refuseStandardStreams(program, {o.input, o.output, o.compare}); rc >= 0)
    return rc;
  app::installInterruptHandlers();  // Ctrl-C stops at the next batch of rays

  if (!endsWithPng(o.output)) return usage(program, "output '" + o.output + "' must end in .png");
  if (int rc = app::refuseExistingOutputs(program, {{o.output, "output"}}, o.force); rc >= 0)
    return rc;
  if (!(o.fov > 0.0 && o.fov < 180.0))
    return usage(program, "--fov " + detail::formatNumber(o.fov) + " is outside (0, 180) degrees");
  if (!allFinite(o.eye) || !allFinite(o.target))
    return usage(program, "--eye and --target must be finite");
  if (o.eye.size() == 3 && o.target.size() == 3 && o.eye == o.target)
    return usage(program, "--eye and --target must differ");
  UpFrame frame;
  if (!makeUpFrame(o.up, &frame)) return usage(program, "--up " + o.up + ": must be x, y or z");
  if (o.samples < 1 || o.samples > kMaxSamples) {
    return usage(program, "--samples " + std::to_string(o.samples) + " is outside 1.." +
                              std::to_string(kMaxSamples));
  }
  ColorMode mode;
  if (!parseColorMode(o.color, &mode))
    return usage(program, "--color " + o.color + ": must be shade, normal, height or refcount");
  if (app.count("--refcount-height") > 0 && mode != ColorMode::kRefcount)
    return usage(program, "--refcount-height needs --color refcount");
  if (app.count("--gpu-device") > 0 && !o.gpu) return usage(program, "--gpu-device needs --gpu");
  if (const std::string m = gpuUsageError(o.gpu, o.gpuDevice); !m.empty()) return usage(program, m);
  if (app.count("--ortho-width") > 0) {
    if (!o.ortho) return usage(program, "--ortho-width needs --ortho");
    if (!(std::isfinite(o.orthoWidth) && o.orthoWidth > 0)) {
      return usage(program, "--ortho-width " + detail::formatNumber(o.orthoWidth) +
                                " must be finite and positive");
    }
  }
  std::vector<io::SceneFormat> formats;
  for (const std::string& p : {o.input, o.compare}) {
    if (p.empty()) continue;
    formats.push_back(app::builtInMemory(p) ? io::sceneFormatOf(p) : io::SceneFormat::kLsvdag);
  }
  if (const std::string m = app::checkInputOptions(app, o.in, formats); !m.empty())
    return usage(program, m);

  std::string usageError;
  Result<Scene> scene = openScene(o.input, o, usageError);
  if (!scene) return app::fail(program, scene.status());
  if (!usageError.empty()) return usage(program, usageError);
  std::optional<DagView> view = std::move(scene->view);
  const int refcountHeight =
      o.refcountHeight >= 0 ? o.refcountHeight : std::min(std::max(2, o.lod + 1), scene->levels);
  if (mode == ColorMode::kRefcount) {
    const int lowest = std::max(2, o.lod + 1);
    if (refcountHeight < lowest || refcountHeight > scene->levels) {
      return usage(program, "--refcount-height " + std::to_string(refcountHeight) + " is outside " +
                                std::to_string(lowest) + ".." + std::to_string(scene->levels) +
                                " (from max(2, lod + 1) to the " + std::to_string(scene->levels) +
                                " levels of " + o.input + ")");
    }
  }
  std::optional<DagView> other;
  if (!o.compare.empty()) {
    Result<Scene> second = openScene(o.compare, o, usageError);
    if (!second) return app::fail(program, second.status());
    if (second->levels != scene->levels) {
      return app::fail(program,
                       invalidArgument("--compare needs the same levels: " + o.input + " has " +
                                       std::to_string(scene->levels) + ", " + o.compare + " has " +
                                       std::to_string(second->levels)));
    }
    if (!usageError.empty()) return usage(program, usageError);
    other = std::move(second->view);
  }

  // The occupied box at --lod (the whole scene when it is empty).
  VoxelBox box = view->occupiedBox(o.lod);
  if (box.lo == box.hi) {
    const uint32_t side = uint32_t{1} << view->levels();
    box.hi = {side, side, side};
  }
  const V3 worldLo = view->voxelToWorld({double(box.lo[0]), double(box.lo[1]), double(box.lo[2])});
  const V3 worldHi = view->voxelToWorld({double(box.hi[0]), double(box.hi[1]), double(box.hi[2])});
  const V3 centre = scale(add(worldLo, worldHi), 0.5);
  const V3 back = normalized(frame.toWorld(kDefaultViewDirection));
  Camera camera;
  if (o.eye.size() != 3 && o.target.size() != 3 && !o.ortho) {
    camera = makeCamera(add(centre, back), centre, o.fov, o.width, o.height, frame);
    fitPerspective(camera, worldLo, worldHi);
  } else {
    const V3 target = o.target.size() == 3 ? V3{o.target[0], o.target[1], o.target[2]} : centre;
    V3 eye;
    if (o.eye.size() == 3) {
      eye = {o.eye[0], o.eye[1], o.eye[2]};
      if (eye == target) return usage(program, "--eye is the target point; give another --eye");
    } else {
      const Camera towards = makeCamera(add(target, back), target, o.fov, o.width, o.height, frame);
      eye = add(target, scale(back, frameDistance(towards, worldLo, worldHi)));
    }
    camera = makeCamera(eye, target, o.fov, o.width, o.height, frame);
  }
  if (o.ortho) {
    camera.ortho = true;
    camera.halfWidth =
        (o.orthoWidth > 0 ? o.orthoWidth : orthoFrameWidth(camera, worldLo, worldHi)) / 2;
  }

  Shader shader;
  shader.mode = mode;
  shader.frame = frame;
  shader.light = normalized(frame.toWorld(normalized(kLightDirection)));
  shader.heightLo = box.lo[frame.upAxis];
  shader.heightHi = box.hi[frame.upAxis];
  std::vector<NodeCount> counts;
  if (mode == ColorMode::kRefcount) {
    Result<std::vector<NodeCount>> c = view->referenceCounts(refcountHeight);
    if (!c)
      return app::fail(program, Status(c.status().code(), o.input + ": " + c.status().message()));
    counts = std::move(c).value();
    uint64_t most = 1;
    for (const NodeCount& n : counts) most = std::max(most, n.count);
    shader.counts = &counts;
    shader.logMaxCount = std::log(static_cast<double>(most));
  }

  // Rays in batches of whole pixels, each pixel's samples together.
  const int n = o.samples;
  const size_t perPixel = static_cast<size_t>(n) * static_cast<size_t>(n);
  const size_t pixels = static_cast<size_t>(o.width) * static_cast<size_t>(o.height);
  const size_t batchPixels = std::min(pixels, std::max<size_t>(1, kRaysPerBatch / perPixel));
  std::vector<uint8_t> rgb(pixels * 3);
  std::vector<Ray> rays(batchPixels * perPixel);
  std::vector<RayHit> hits(rays.size()), otherHits(other ? rays.size() : 0);
  RayCastOptions cast{o.lod, o.threads};
  if (mode == ColorMode::kRefcount) cast.nodeHeight = refcountHeight;
  cast.shadows = o.shadows;
  cast.toLight = shader.light;  // world and voxel directions agree (a scale and a shift)
  RayCastOptions castOther{o.lod, o.threads};
  Result<Caster> caster = Caster::make(*view, o.gpu, o.gpuDevice, o.input);
  if (!caster) return app::fail(program, caster.status());
  std::optional<Caster> otherCaster;
  if (other) {
    Result<Caster> c = Caster::make(*other, o.gpu, o.gpuDevice, o.compare);
    if (!c) return app::fail(program, c.status());
    otherCaster.emplace(std::move(c).value());
  }
  // --pixel-lod: the footprint of a sample, in voxels, per unit of t (the
  // voxel direction is the world one over the voxel size, and t the
  // distance along the view axis) or, with --ortho, constant.
  const double voxelSize = view->transform().voxelSize;
  const double coneSpread =
      o.pixelLod && !camera.ortho ? 2.0 * camera.tanHalfFov / o.height / n / voxelSize : 0.0;
  const double coneWidth =
      o.pixelLod && camera.ortho ? 2.0 * camera.halfWidth / o.width / n / voxelSize : 0.0;
  const double backgroundColour[3] = {kBackground[0] / 255.0, kBackground[1] / 255.0,
                                      kBackground[2] / 255.0};
  app::ProgressBar bar(!o.quiet);
  double traceSeconds = 0;
  uint64_t raysCast = 0, changed = 0;
  for (size_t first = 0; first < pixels; first += batchPixels) {
    const size_t count = std::min(batchPixels, pixels - first);
    for (size_t i = 0; i < count; ++i) {
      const int x = static_cast<int>((first + i) % static_cast<size_t>(o.width));
      const int y = static_cast<int>((first + i) / static_cast<size_t>(o.width));
      for (size_t s = 0; s < perPixel; ++s) {
        double jx = 0.5, jy = 0.5;
        if (n > 1) {
          const uint64_t h = mix64((first + i) * perPixel + s);
          jx = static_cast<double>(h >> 40) * 0x1p-24;
          jy = static_cast<double>(h >> 16 & 0xFFFFFF) * 0x1p-24;
        }
        const double px = x + (static_cast<double>(s % n) + jx) / n;
        const double py = y + (static_cast<double>(s / n) + jy) / n;
        const V3 from = camera.origin(px, py);
        Ray& r = rays[i * perPixel + s];
        r.origin = view->worldToVoxel(from);
        r.direction = sub(view->worldToVoxel(add(from, camera.direction(px, py))), r.origin);
        r.coneWidth = coneWidth;
        r.coneSpread = coneSpread;
      }
    }
    const size_t castCount = count * perPixel;
    const Clock::time_point start = Clock::now();
    Status traced = caster->cast(rays.data(), castCount, hits.data(), cast);
    if (traced.isOk() && other)
      traced = otherCaster->cast(rays.data(), castCount, otherHits.data(), castOther);
    if (!traced) {
      bar.finish();
      return app::fail(program, traced);
    }
    traceSeconds += std::chrono::duration<double>(Clock::now() - start).count();
    raysCast += other ? 2 * castCount : castCount;
    if (o.shadows) {  // the shadow rays: one per hit with a normal
      for (size_t k = 0; k < castCount; ++k) raysCast += hits[k].normal != std::array<int, 3>{};
    }
    // A node no valid file holds: the picture would be wrong, and a file
    // full of them would make every ray search the whole scene.
    for (size_t k = 0; k < castCount; ++k) {
      const bool mine = hits[k].corrupt, theirs = other && otherHits[k].corrupt;
      if (mine || theirs) {
        bar.finish();
        return app::fail(program,
                         Status(StatusCode::kCorruptFile,
                                (mine ? o.input : o.compare) +
                                    ": the node data is damaged: a ray met a node that no valid "
                                    "file holds (lsvdag-validate says where)"));
      }
    }
    for (size_t i = 0; i < count; ++i) {
      double sum[3] = {0, 0, 0};
      bool pixelChanged = false;
      for (size_t s = 0; s < perPixel; ++s) {
        const size_t k = i * perPixel + s;
        const RayHit& a = hits[k];
        double c[3];
        if (other && !sameHit(a, otherHits[k])) {
          const RayHit& b = otherHits[k];
          shader.colour(a.hit && (!b.hit || a.t <= b.t) ? a : b, true, c);
          pixelChanged = true;
        } else if (a.hit) {
          shader.colour(a, false, c);
        } else {
          std::copy(backgroundColour, backgroundColour + 3, c);
        }
        for (int ch = 0; ch < 3; ++ch) sum[ch] += c[ch];
      }
      uint8_t* px = rgb.data() + 3 * (first + i);
      for (int ch = 0; ch < 3; ++ch) px[ch] = to8(sum[ch] / static_cast<double>(perPixel));
      changed += pixelChanged;
    }
    const size_t rowsDone = (first + count) / static_cast<size_t>(o.width);
    bar.update({"render", rowsDone, static_cast<uint64_t>(o.height), 0});
    if (app::interrupted()) {
      bar.finish();
      return app::fail(program, cancelled("rendering interrupted"));
    }
  }
  bar.finish();

  if (Status s = writePng(o.output, rgb, o.width, o.height); !s) return app::fail(program, s);
  if (!o.quiet) {
    std::cout << o.output << ": " << o.width << "x" << o.height << ", lod " << o.lod << ", --eye "
              << vecText(camera.eye) << " --target " << vecText(camera.target) << " --up "
              << frame.name;
    if (camera.ortho) {
      std::cout << " --ortho --ortho-width " << detail::formatNumber(2 * camera.halfWidth);
    } else {
      std::cout << " --fov " << detail::formatNumber(o.fov);
    }
    if (n > 1) std::cout << " --samples " << n;
    if (mode != ColorMode::kShade) std::cout << " --color " << o.color;
    if (mode == ColorMode::kRefcount) std::cout << " --refcount-height " << refcountHeight;
    if (o.shadows) std::cout << " --shadows";
    if (o.pixelLod) std::cout << " --pixel-lod";
    if (other) std::cout << ", " << changed << " of " << pixels << " pixels changed (red)";
    std::cout << "\n";
  }
  if (o.stats) {
    char line[160];
    std::snprintf(line, sizeof line, "rays %llu  seconds %.6f  rays/s %.0f",
                  static_cast<unsigned long long>(raysCast), traceSeconds,
                  traceSeconds > 0 ? static_cast<double>(raysCast) / traceSeconds : 0.0);
    std::cout << line << "  device " << caster->deviceName() << "\n";
  }
  std::cout.flush();
  if (!std::cout) {
    std::cerr << program << ": cannot write to standard output\n";
    return app::kExitFailure;
  }
  return app::kExitOk;
}

int main(int argc, char** argv) {
  return lsvdag::app::runGuarded("lsvdag-render", [&] { return mainBody(argc, argv); });
}
