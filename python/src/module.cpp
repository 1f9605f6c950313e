// The Python module's native part, lsvdag._lsvdag: views of scenes with
// queries and ray casting on numpy arrays, scenes built from numpy voxels, and
// the conversion, information and comparison of the command-line tools run
// through the same code. python/lsvdag/__init__.py wraps it; the docstrings
// and type stubs there document the API.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app_support.h"
#include "cli.h"
#include "info_report.h"
#include "input_options.h"
#include "lsvdag/build.h"
#include "lsvdag/dag.h"
#include "lsvdag/diff.h"
#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "lsvdag/io/scene_io.h"
#include "lsvdag/version.h"
#include "lsvdag/view.h"
#include "pipeline.h"
#include "report.h"

namespace py = pybind11;
using namespace lsvdag;

namespace {

// A failed Status on the way to Python: lsvdag.Error(message) with .code.
struct StatusError {
  Status status;
};

[[noreturn]] void raise(const Status& s) { throw StatusError{s}; }

template <typename T>
T unwrap(Result<T>&& r) {
  if (!r) raise(r.status());
  return std::move(r).value();
}

// The stable code names Python sees: "invalid_argument", "io_error", ...
const char* codeName(StatusCode c) {
  switch (c) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid_argument";
    case StatusCode::kInvalidInput:
      return "invalid_input";
    case StatusCode::kCorruptFile:
      return "corrupt_file";
    case StatusCode::kUnsupportedFormat:
      return "unsupported_format";
    case StatusCode::kIoError:
      return "io_error";
    case StatusCode::kOutOfRange:
      return "out_of_range";
    case StatusCode::kCancelled:
      return "cancelled";
    case StatusCode::kInternal:
      return "internal";
  }
  return "unknown";
}

// Calls into the library with the GIL released, and sees Ctrl-C: the
// library's progress callback (called on this thread) takes the GIL back,
// lets Python run its signal handlers and the user's callback, and cancels
// the work when either raised. The Python exception is raised again once the
// library returned.
class Interruptible {
 public:
  explicit Interruptible(py::object callback) : callback_(std::move(callback)) {}

  ProgressCallback callback() {
    return [this](const Progress& p) -> bool {
      py::gil_scoped_acquire gil;
      if (error_) return false;
      if (PyErr_CheckSignals() != 0) {
        error_ = std::make_unique<py::error_already_set>();
        return false;
      }
      if (!callback_.is_none()) {
        try {
          py::object r = callback_(std::string(p.phase), p.done, p.total);
          if (!r.is_none() && !r.cast<bool>()) cancelledByCallback_ = true;
        } catch (py::error_already_set& e) {
          error_ = std::make_unique<py::error_already_set>(std::move(e));
          return false;
        }
      }
      return !cancelledByCallback_;
    };
  }

  // After the library call, with the GIL held: raises what the callback
  // caught, else lsvdag.Error for a failed status.
  void check(const Status& s) {
    if (error_) {
      py::error_already_set e = std::move(*error_);
      error_.reset();
      throw e;
    }
    if (!s.isOk()) raise(s);
  }

 private:
  py::object callback_;
  std::unique_ptr<py::error_already_set> error_;
  bool cancelledByCallback_ = false;
};

// Between two slices of a long loop without progress reports (the ray casts):
// Ctrl-C raises KeyboardInterrupt.
void checkSignals() {
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

// ---------------------------------------------------------------------------
// Arrays.

using Points = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;
using Vectors = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An (N, 3) array, or one triple, as (N, 3).
template <typename A>
A asRows(const py::handle& obj, const char* what) {
  A a = A::ensure(obj);
  if (!a) throw py::type_error(std::string(what) + " must be an array of numbers");
  if (a.ndim() == 1 && a.shape(0) == 3) a = a.reshape({py::ssize_t{1}, py::ssize_t{3}});
  if (a.ndim() != 2 || a.shape(1) != 3) {
    throw py::value_error(std::string(what) + " must have shape (N, 3), not " +
                          std::string(py::str(py::make_tuple(a.request().shape))));
  }
  return a;
}

py::array_t<uint32_t> cellsArray(const std::vector<std::array<uint32_t, 3>>& cells) {
  py::array_t<uint32_t> out({py::ssize_t(cells.size()), py::ssize_t{3}});
  if (!cells.empty()) std::memcpy(out.mutable_data(), cells.data(), cells.size() * 12);
  return out;
}

std::array<uint32_t, 3> boxCorner(const std::vector<int64_t>& v, const char* what, int levels) {
  if (v.size() != 3) throw py::value_error(std::string(what) + " must be three coordinates");
  std::array<uint32_t, 3> c{};
  const int64_t side = int64_t{1} << levels;
  for (int i = 0; i < 3; ++i) c[size_t(i)] = uint32_t(std::clamp<int64_t>(v[size_t(i)], 0, side));
  return c;
}

// ---------------------------------------------------------------------------
// Views.

struct View {
  DagView view;
  std::string path;

  int checkLod(int lod) const {
    if (lod < 0 || lod > view.levels()) {
      raise(invalidArgument(path + ": lod " + std::to_string(lod) + " outside [0, " +
                            std::to_string(view.levels()) + "]"));
    }
    return lod;
  }

  py::array_t<bool> contains(const py::handle& points, int lod) const {
    checkLod(lod);
    const Points p = asRows<Points>(points, "points");
    const py::ssize_t n = p.shape(0);
    py::array_t<bool> out(n);
    const int64_t* in = p.data();
    bool* o = out.mutable_data();
    const int64_t side = int64_t{1} << view.levels();
    {
      py::gil_scoped_release release;
      for (py::ssize_t i = 0; i < n; ++i) {
        const int64_t x = in[3 * i], y = in[3 * i + 1], z = in[3 * i + 2];
        const bool inside = x >= 0 && y >= 0 && z >= 0 && x < side && y < side && z < side;
        o[i] = inside && view.contains(uint32_t(x), uint32_t(y), uint32_t(z), lod);
      }
    }
    return out;
  }

  uint64_t countInBox(const std::vector<int64_t>& lo, const std::vector<int64_t>& hi,
                      int lod) const {
    checkLod(lod);
    const auto a = boxCorner(lo, "lo", view.levels()), b = boxCorner(hi, "hi", view.levels());
    py::gil_scoped_release release;
    return view.countInBox(a, b, lod);
  }

  // The solid cells at `lod` in [lo, hi), in Morton order.
  py::array_t<uint32_t> voxels(int lod, const std::optional<std::vector<int64_t>>& lo,
                               const std::optional<std::vector<int64_t>>& hi) const {
    checkLod(lod);
    const int64_t side = int64_t{1} << view.levels();
    const auto a = boxCorner(lo.value_or(std::vector<int64_t>{0, 0, 0}), "lo", view.levels());
    const auto b =
        boxCorner(hi.value_or(std::vector<int64_t>{side, side, side}), "hi", view.levels());
    std::vector<std::array<uint32_t, 3>> cells;
    {
      py::gil_scoped_release release;
      const uint64_t n = view.countInBox(a, b, lod);
      cells.reserve(size_t(n));
      view.forEachInBox(
          a, b, [&](const std::array<uint32_t, 3>& c) { cells.push_back(c); }, lod);
    }
    return cellsArray(cells);
  }

  py::dict occupiedBox(int lod) const {
    checkLod(lod);
    VoxelBox b;
    {
      py::gil_scoped_release release;
      b = view.occupiedBox(lod);
    }
    py::dict d;
    d["lo"] = py::make_tuple(b.lo[0], b.lo[1], b.lo[2]);
    d["hi"] = py::make_tuple(b.hi[0], b.hi[1], b.hi[2]);
    return d;
  }

  // Rays in voxel coordinates; hits as arrays. Cast in slices, with Ctrl-C
  // seen between them.
  py::dict castRays(const py::handle& origins, const py::handle& directions, int lod, double tMin,
                    double tMax, int threads, double coneWidth, double coneSpread, bool shadows,
                    const std::vector<double>& toLight) const {
    checkLod(lod);
    if (!(std::isfinite(coneWidth) && coneWidth >= 0) ||
        !(std::isfinite(coneSpread) && coneSpread >= 0)) {
      throw py::value_error("cone_width and cone_spread must be finite and not negative");
    }
    if (toLight.size() != 3 || !std::isfinite(toLight[0]) || !std::isfinite(toLight[1]) ||
        !std::isfinite(toLight[2]) || (toLight[0] == 0 && toLight[1] == 0 && toLight[2] == 0)) {
      throw py::value_error("to_light must be three finite numbers, not all zero");
    }
    const Vectors o = asRows<Vectors>(origins, "origins");
    const Vectors d = asRows<Vectors>(directions, "directions");
    const py::ssize_t n = o.shape(0);
    if (d.shape(0) != n && d.shape(0) != 1) {
      throw py::value_error(
          "origins and directions must have the same number of rows (or one "
          "direction for all)");
    }
    const bool oneDirection = d.shape(0) == 1 && n != 1;
    py::array_t<bool> hit(n);
    py::array_t<double> t(n);
    py::array_t<uint32_t> cell({n, py::ssize_t{3}});
    py::array_t<int8_t> normal({n, py::ssize_t{3}});
    py::array_t<int8_t> hitLod(n);
    py::array_t<bool> shadowed(n);
    bool corrupt = false;
    const double* po = o.data();
    const double* pd = d.data();
    bool* ph = hit.mutable_data();
    double* pt = t.mutable_data();
    uint32_t* pc = cell.mutable_data();
    int8_t* pn = normal.mutable_data();
    int8_t* pl = hitLod.mutable_data();
    bool* ps = shadowed.mutable_data();
    RayCastOptions options;
    options.lod = lod;
    options.threads = threads;
    options.shadows = shadows;
    options.toLight = {toLight[0], toLight[1], toLight[2]};
    constexpr py::ssize_t kSlice = py::ssize_t{1} << 18;
    std::vector<Ray> rays;
    std::vector<RayHit> hits;
    for (py::ssize_t begin = 0; begin < n; begin += kSlice) {
      const py::ssize_t count = std::min(kSlice, n - begin);
      {
        py::gil_scoped_release release;
        rays.resize(size_t(count));
        hits.resize(size_t(count));
        for (py::ssize_t i = 0; i < count; ++i) {
          const py::ssize_t r = begin + i, dr = oneDirection ? 0 : r;
          Ray& ray = rays[size_t(i)];
          ray.origin = {po[3 * r], po[3 * r + 1], po[3 * r + 2]};
          ray.direction = {pd[3 * dr], pd[3 * dr + 1], pd[3 * dr + 2]};
          ray.tMin = tMin;
          ray.tMax = tMax;
          ray.coneWidth = coneWidth;
          ray.coneSpread = coneSpread;
        }
        view.castRays(rays.data(), size_t(count), hits.data(), options);
        for (py::ssize_t i = 0; i < count; ++i) {
          const RayHit& h = hits[size_t(i)];
          const py::ssize_t r = begin + i;
          ph[r] = h.hit;
          pt[r] = h.hit ? h.t : std::numeric_limits<double>::infinity();
          pl[r] = int8_t(h.lod);
          ps[r] = h.shadowed;
          for (int k = 0; k < 3; ++k) {
            pc[3 * r + k] = h.cell[size_t(k)];
            pn[3 * r + k] = int8_t(h.normal[size_t(k)]);
          }
          corrupt = corrupt || h.corrupt;
        }
      }
      checkSignals();
    }
    if (corrupt) {
      raise(Status(StatusCode::kCorruptFile,
                   path + ": the node data is damaged (a ray met a node no valid file holds)"));
    }
    py::dict out;
    out["hit"] = hit;
    out["t"] = t;
    out["cell"] = cell;
    out["normal"] = normal;
    out["lod"] = hitLod;
    out["shadowed"] = shadowed;
    return out;
  }

  py::array_t<double> transformPoints(const py::handle& points, bool toWorld) const {
    const Vectors p = asRows<Vectors>(points, "points");
    const py::ssize_t n = p.shape(0);
    py::array_t<double> out({n, py::ssize_t{3}});
    const double* in = p.data();
    double* o = out.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      const std::array<double, 3> v{in[3 * i], in[3 * i + 1], in[3 * i + 2]};
      const std::array<double, 3> w = toWorld ? view.voxelToWorld(v) : view.worldToVoxel(v);
      for (int k = 0; k < 3; ++k) o[3 * i + k] = w[size_t(k)];
    }
    return out;
  }
};

py::dict transformDict(const GridTransform& t) {
  py::dict d;
  d["origin"] = py::make_tuple(t.origin[0], t.origin[1], t.origin[2]);
  d["voxel_size"] = t.voxelSize;
  return d;
}

// A scene read whole: a .lsvdag file is decoded; another input is built.
io::Scene readAnyScene(const std::string& path, int levels, int threads, py::object progress) {
  Interruptible guard(std::move(progress));
  io::SceneOptions so;
  so.levels = levels;
  so.build.threads = threads;
  so.build.progress = guard.callback();
  Result<io::Scene> scene = invalidInput("not read");
  {
    py::gil_scoped_release release;
    scene = io::readScene(path, so);
  }
  guard.check(scene.status());
  return std::move(scene).value();
}

View openView(const std::string& path, int lod, int levels, int threads, py::object progress) {
  if (!app::builtInMemory(path)) {
    Result<DagView> v = invalidInput("not read");
    {
      py::gil_scoped_release release;
      v = DagView::openFile(path, ViewOptions{lod});
    }
    return View{unwrap(std::move(v)), path};
  }
  io::Scene scene = readAnyScene(path, levels, threads, std::move(progress));
  Result<std::vector<uint8_t>> bytes = encodeFile(scene.dag, scene.metadata);
  if (!bytes) raise(bytes.status());
  return View{unwrap(DagView::fromEncoded(std::move(bytes).value(), ViewOptions{lod}, path)), path};
}

// ---------------------------------------------------------------------------
// Scenes built in memory.

struct Scene {
  Dag dag;
  Metadata metadata;

  void save(const std::string& path, const std::string& encoding, bool zstd, bool force) const {
    NodeEncoding e;
    if (!parseEncoding(encoding, &e)) raise(invalidArgument("unknown encoding '" + encoding + "'"));
    if (!force) {
      std::error_code ec;
      if (std::filesystem::exists(std::filesystem::symlink_status(path, ec))) {
        raise(invalidArgument("output '" + path +
                              "' exists; it is kept. Give force=True to overwrite it"));
      }
    }
    WriteOptions w;
    w.encoding = e;
    if (zstd) w.nodeCompression = SectionCompression::kZstd;
    Status s;
    {
      py::gil_scoped_release release;
      s = writeFile(path, dag, metadata, w);
    }
    if (!s.isOk()) raise(s);
  }

  View view(int lod) const {
    Result<std::vector<uint8_t>> bytes = encodeFile(dag, metadata);
    if (!bytes) raise(bytes.status());
    return View{unwrap(DagView::fromEncoded(std::move(bytes).value(), ViewOptions{lod}, "scene")),
                "scene"};
  }
};

Scene fromVoxels(const py::handle& coords, int levels, double voxelSize,
                 const std::vector<double>& origin, int threads) {
  if (levels < 1 || levels > kMaxLevels) {
    raise(invalidArgument("levels " + std::to_string(levels) + " outside [1, " +
                          std::to_string(kMaxLevels) + "]"));
  }
  if (origin.size() != 3) throw py::value_error("origin must be three numbers");
  const Points p = asRows<Points>(coords, "coords");
  const py::ssize_t n = p.shape(0);
  const int64_t side = int64_t{1} << levels;
  std::vector<std::array<uint32_t, 3>> voxels(static_cast<size_t>(n));
  const int64_t* in = p.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const int64_t c = in[3 * i + k];
      if (c < 0 || c >= side) {
        raise(invalidArgument("coordinate " + std::to_string(c) + " of voxel " + std::to_string(i) +
                              " is outside [0, " + std::to_string(side) + ") for levels " +
                              std::to_string(levels)));
      }
      voxels[size_t(i)][size_t(k)] = uint32_t(c);
    }
  }
  GridTransform t;
  t.voxelSize = voxelSize;
  t.origin = {origin[0], origin[1], origin[2]};
  Scene s;
  Result<BuildResult> built = invalidInput("not built");
  {
    py::gil_scoped_release release;
    Result<std::unique_ptr<VoxelSource>> source = makeVoxelListSource(levels, std::move(voxels), t);
    if (!source) {
      built = source.status();
    } else {
      BuildOptions b;
      b.threads = threads;
      built = buildDag(**source, b);
    }
  }
  s.dag = std::move(unwrap(std::move(built)).dag);
  s.metadata[kMetaProducer] = std::string("lsvdag (Python) ") + libraryVersion();
  s.metadata[kMetaOptions] = "levels=" + std::to_string(levels) + " from=numpy";
  return s;
}

// ---------------------------------------------------------------------------
// The tools' work.

// lsvdag-convert's run for argv (the options as on its command line): the
// statistics of --stats-json as JSON text. A usage error raises ValueError
// with the tool's message.
std::string convertArgs(const std::vector<std::string>& args, py::object progress) {
  std::vector<std::string> argv = {"lsvdag-convert"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> ptrs;
  for (std::string& a : argv) ptrs.push_back(a.data());
  convert::Options o;
  std::ostringstream err;
  int rc = 0;
  {
    // The command line's messages go to std::cerr: caught for the exception.
    std::streambuf* old = std::cerr.rdbuf(err.rdbuf());
    rc = convert::parseCommandLine(int(ptrs.size()), ptrs.data(), o);
    std::cerr.rdbuf(old);
  }
  if (rc >= 0) {
    std::string m = err.str();
    const std::string hint = "Run with --help for more information.";
    if (const size_t at = m.find(hint); at != std::string::npos) m.erase(at);
    while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
    throw py::value_error(m.empty() ? "invalid options" : m);
  }
  o.quiet = true;
  Interruptible guard(std::move(progress));
  app::ProgressBar bar(guard.callback());
  std::string usage;
  Result<convert::Run> r = invalidInput("not run");
  {
    py::gil_scoped_release release;
    r = convert::run(o, bar, &usage);
  }
  if (!usage.empty()) throw py::value_error("lsvdag-convert: " + usage);
  guard.check(r.status());
  if (Status s = convert::writeStatsJsonOrDropOutput(o, *r); !s.isOk()) raise(s);
  return convert::statsJson(o, *r);
}

// lsvdag-info --json for `path`.
std::string infoJson(const std::string& path, int levels, int threads, py::object progress) {
  if (!app::builtInMemory(path)) {
    Result<FileContents> file = invalidInput("not read");
    {
      py::gil_scoped_release release;
      file = readFile(path);
    }
    if (!file) raise(file.status());
    return info::toJson(path, *file, dagSizes(file->dag));
  }
  io::Scene scene = readAnyScene(path, levels, threads, std::move(progress));
  return info::builtJson(path, scene, dagSizes(scene.dag));
}

Dag loadDag(const std::string& path, int levels, int threads) {
  if (app::builtInMemory(path))
    return std::move(readAnyScene(path, levels, threads, py::none()).dag);
  Result<FileContents> file = invalidInput("not read");
  {
    py::gil_scoped_release release;
    file = readFile(path);
  }
  if (!file) raise(file.status());
  return std::move(file->dag);
}

py::dict diffDags(const Dag& a, const Dag& b, const std::string& what) {
  Result<VoxelDiff> d = invalidInput("not compared");
  {
    py::gil_scoped_release release;
    d = diffVoxels(a, b);
  }
  if (!d) raise(Status(d.status().code(), what + ": " + d.status().message()));
  py::dict out;
  out["voxels_a"] = d->voxelsA;
  out["voxels_b"] = d->voxelsB;
  out["differing"] = d->differing;
  out["error"] = d->error();
  return out;
}

}  // namespace

PYBIND11_MODULE(_lsvdag, m) {
  m.doc() = "liblsvdag's native part; use the lsvdag package.";
  m.attr("__version__") = libraryVersion();
  m.attr("max_levels") = kMaxLevels;

  static py::exception<StatusError> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusError& e) {
      py::object instance = py::handle(error.ptr())(e.status.message());
      instance.attr("code") = codeName(e.status.code());
      instance.attr("message") = e.status.message();
      PyErr_SetObject(error.ptr(), instance.ptr());
    }
  });

  py::class_<View>(m, "View")
      .def_property_readonly("path", [](const View& v) { return v.path; })
      .def_property_readonly("levels", [](const View& v) { return v.view.levels(); })
      .def_property_readonly("finest_lod", [](const View& v) { return v.view.finestLod(); })
      .def_property_readonly("voxel_count", [](const View& v) { return v.view.voxelCount(); })
      .def_property_readonly("transform",
                             [](const View& v) { return transformDict(v.view.transform()); })
      .def_property_readonly("node_bytes", [](const View& v) { return v.view.nodeBytes(); })
      .def_property_readonly("mapped", [](const View& v) { return v.view.mapped(); })
      .def("contains", &View::contains, py::arg("points"), py::arg("lod") = 0)
      .def("count_in_box", &View::countInBox, py::arg("lo"), py::arg("hi"), py::arg("lod") = 0)
      .def("voxels", &View::voxels, py::arg("lod") = 0, py::arg("lo") = py::none(),
           py::arg("hi") = py::none())
      .def("occupied_box", &View::occupiedBox, py::arg("lod") = 0)
      .def("cast_rays", &View::castRays, py::arg("origins"), py::arg("directions"),
           py::arg("lod") = 0, py::arg("t_min") = 0.0, py::arg("t_max") = 1e300,
           py::arg("threads") = 0, py::arg("cone_width") = 0.0, py::arg("cone_spread") = 0.0,
           py::arg("shadows") = false, py::arg("to_light") = std::vector<double>{0, 1, 0})
      .def("voxel_to_world",
           [](const View& v, const py::handle& p) { return v.transformPoints(p, true); })
      .def("world_to_voxel",
           [](const View& v, const py::handle& p) { return v.transformPoints(p, false); });

  py::class_<Scene>(m, "Scene")
      .def_property_readonly("levels", [](const Scene& s) { return s.dag.levels; })
      .def_property_readonly("voxel_count", [](const Scene& s) { return voxelCount(s.dag); })
      .def_property_readonly("node_count", [](const Scene& s) { return s.dag.totalNodes(); })
      .def_property_readonly("transform",
                             [](const Scene& s) { return transformDict(s.dag.transform); })
      .def_property_readonly("metadata", [](const Scene& s) { return s.metadata; })
      .def("save", &Scene::save, py::arg("path"), py::arg("encoding") = "svdag",
           py::arg("zstd") = false, py::arg("force") = false)
      .def("view", &Scene::view, py::arg("lod") = 0);

  m.def("open", &openView, py::arg("path"), py::arg("lod") = 0, py::arg("levels") = 0,
        py::arg("threads") = 0, py::arg("progress") = py::none());
  m.def("from_voxels", &fromVoxels, py::arg("coords"), py::arg("levels"),
        py::arg("voxel_size") = 1.0, py::arg("origin") = std::vector<double>{0, 0, 0},
        py::arg("threads") = 0);
  m.def(
      "read_scene",
      [](const std::string& path, int levels, int threads, py::object progress) {
        io::Scene s = readAnyScene(path, levels, threads, std::move(progress));
        return Scene{std::move(s.dag), std::move(s.metadata)};
      },
      py::arg("path"), py::arg("levels") = 0, py::arg("threads") = 0,
      py::arg("progress") = py::none());
  m.def("convert_args", &convertArgs, py::arg("args"), py::arg("progress") = py::none());
  m.def("info_json", &infoJson, py::arg("path"), py::arg("levels") = 0, py::arg("threads") = 0,
        py::arg("progress") = py::none());
  m.def(
      "diff_paths",
      [](const std::string& a, const std::string& b, int levels, int threads) {
        const Dag da = loadDag(a, levels, threads);
        const Dag db = loadDag(b, levels, threads);
        py::dict d = diffDags(da, db, a + " vs " + b);
        d["a"] = a;
        d["b"] = b;
        return d;
      },
      py::arg("a"), py::arg("b"), py::arg("levels") = 0, py::arg("threads") = 0);
  m.def(
      "diff_scenes",
      [](const Scene& a, const Scene& b) { return diffDags(a.dag, b.dag, "scenes"); }, py::arg("a"),
      py::arg("b"));
}
