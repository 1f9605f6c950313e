#include "support/test_support.h"

#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace lsvdag::testing {

uint64_t morton(uint32_t x, uint32_t y, uint32_t z) {
  uint64_t m = 0;
  for (int b = 0; b < 21; ++b) {
    m |= uint64_t{x >> b & 1} << (3 * b);
    m |= uint64_t{y >> b & 1} << (3 * b + 1);
    m |= uint64_t{z >> b & 1} << (3 * b + 2);
  }
  return m;
}

Voxel unmorton(uint64_t code) {
  Voxel v{0, 0, 0};
  for (int b = 0; b < 21; ++b) {
    for (int k = 0; k < 3; ++k)
      v[static_cast<size_t>(k)] |= static_cast<uint32_t>(code >> (3 * b + k) & 1) << b;
  }
  return v;
}

std::vector<uint64_t> sortedMorton(const std::vector<Voxel>& voxels) {
  std::vector<uint64_t> m;
  m.reserve(voxels.size());
  for (const Voxel& v : voxels) m.push_back(morton(v[0], v[1], v[2]));
  std::sort(m.begin(), m.end());
  m.erase(std::unique(m.begin(), m.end()), m.end());
  return m;
}

std::vector<uint64_t> visitedMorton(const Dag& dag) {
  std::vector<uint64_t> out;
  forEachVoxel(dag, [&](uint32_t x, uint32_t y, uint32_t z) { out.push_back(morton(x, y, z)); });
  return out;
}

namespace {

std::string describe(uint64_t code) {
  const Voxel v = unmorton(code);
  return "(" + std::to_string(v[0]) + "," + std::to_string(v[1]) + "," + std::to_string(v[2]) + ")";
}

}  // namespace

::testing::AssertionResult sameVoxels(const std::vector<uint64_t>& expected,
                                      const std::vector<uint64_t>& actual) {
  if (expected == actual) return ::testing::AssertionSuccess();
  std::vector<uint64_t> missing, extra;
  std::set_difference(expected.begin(), expected.end(), actual.begin(), actual.end(),
                      std::back_inserter(missing));
  std::set_difference(actual.begin(), actual.end(), expected.begin(), expected.end(),
                      std::back_inserter(extra));
  std::ostringstream os;
  os << "expected " << expected.size() << " voxels, got " << actual.size();
  if (missing.empty() && extra.empty()) os << " (same set, different order or duplicates)";
  os << "; missing " << missing.size() << ":";
  for (size_t i = 0; i < std::min<size_t>(missing.size(), 8); ++i)
    os << " " << describe(missing[i]);
  os << "; extra " << extra.size() << ":";
  for (size_t i = 0; i < std::min<size_t>(extra.size(), 8); ++i) os << " " << describe(extra[i]);
  return ::testing::AssertionFailure() << os.str();
}

::testing::AssertionResult identicalDags(const Dag& a, const Dag& b) {
  if (a.levels != b.levels)
    return ::testing::AssertionFailure() << "levels " << a.levels << " vs " << b.levels;
  for (int k = 0; k < 3; ++k) {
    if (a.transform.origin[k] != b.transform.origin[k])
      return ::testing::AssertionFailure() << "origin differs";
  }
  if (a.transform.voxelSize != b.transform.voxelSize)
    return ::testing::AssertionFailure() << "voxel size differs";
  if (a.leaves != b.leaves) {
    return ::testing::AssertionFailure()
           << "leaves differ (" << a.leaves.size() << " vs " << b.leaves.size() << ")";
  }
  if (a.interior.size() != b.interior.size())
    return ::testing::AssertionFailure() << "interior height count differs";
  for (size_t i = 0; i < a.interior.size(); ++i) {
    const InteriorLevel& x = a.interior[i];
    const InteriorLevel& y = b.interior[i];
    if (x.masks != y.masks || x.firstChild != y.firstChild || x.children != y.children) {
      return ::testing::AssertionFailure() << "height " << i + 3 << " differs (" << x.nodeCount()
                                           << " vs " << y.nodeCount() << " nodes)";
    }
  }
  return ::testing::AssertionSuccess();
}

uint64_t Rng::next() {
  uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint32_t Rng::below(uint32_t n) { return static_cast<uint32_t>(next() % n); }

double Rng::uniform(double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(next() >> 11) * 0x1.0p-53);
}

BuildResult buildResultFromVoxels(int levels, const std::vector<Voxel>& voxels,
                                  const BuildOptions& options) {
  auto source = makeVoxelListSource(levels, voxels);
  EXPECT_TRUE(source.isOk()) << source.status().toString();
  if (!source.isOk()) return BuildResult{};
  auto built = buildDag(**source, options);
  EXPECT_TRUE(built.isOk()) << built.status().toString();
  return built.isOk() ? std::move(built).value() : BuildResult{};
}

BuildResult buildResultFromMesh(const TriangleMesh& mesh, int levels, const MeshFit& fit,
                                const BuildOptions& options) {
  auto source = makeMeshSource(mesh, levels, fit);
  EXPECT_TRUE(source.isOk()) << source.status().toString();
  if (!source.isOk()) return BuildResult{};
  auto built = buildDag(**source, options);
  EXPECT_TRUE(built.isOk()) << built.status().toString();
  return built.isOk() ? std::move(built).value() : BuildResult{};
}

std::vector<Voxel> boxesAndLattice(int levels, uint64_t seed, size_t scattered) {
  Rng rng(seed);
  const uint32_t side = 1u << levels;
  std::vector<Voxel> v;
  for (size_t i = 0; i < scattered; ++i)
    v.push_back({rng.below(side), rng.below(side), rng.below(side)});
  for (int box = 0; box < 4; ++box) {
    const uint32_t s = std::min<uint32_t>(side / 4, 12);
    const uint32_t x0 = rng.below(side - s), y0 = rng.below(side - s), z0 = rng.below(side - s);
    for (uint32_t z = z0; z < z0 + s; ++z)
      for (uint32_t y = y0; y < y0 + s; ++y)
        for (uint32_t x = x0; x < x0 + s; ++x) v.push_back({x, y, z});
  }
  for (uint32_t z = 0; z < side; z += 4)
    for (uint32_t x = 0; x < side; x += 2) v.push_back({x, side / 2, z});
  return v;
}

Dag buildFromVoxels(int levels, const std::vector<Voxel>& voxels, const BuildOptions& options) {
  return buildResultFromVoxels(levels, voxels, options).dag;
}

Dag buildFromMesh(const TriangleMesh& mesh, int levels, const MeshFit& fit,
                  const BuildOptions& options) {
  return buildResultFromMesh(mesh, levels, fit, options).dag;
}

MeshFit cubeFit(double lo, double hi) {
  MeshFit fit;
  fit.useBox = true;
  for (int k = 0; k < 3; ++k) {
    fit.boxMin[k] = lo;
    fit.boxMax[k] = hi;
  }
  return fit;
}

void addTriangle(TriangleMesh& mesh, const std::array<double, 9>& v) {
  const uint32_t base = static_cast<uint32_t>(mesh.vertexCount());
  for (double c : v) mesh.positions.push_back(static_cast<float>(c));
  for (uint32_t i = 0; i < 3; ++i) mesh.indices.push_back(base + i);
}

TriangleMesh randomMesh(uint64_t seed, int triangles) {
  Rng rng(seed);
  TriangleMesh mesh;
  for (int t = 0; t < triangles; ++t) {
    std::array<double, 9> v;
    const double s = t % 4 == 0 ? 128 : 12;
    for (int k = 0; k < 3; ++k) v[static_cast<size_t>(k)] = rng.uniform(0, 128);
    for (int i = 3; i < 9; ++i)
      v[static_cast<size_t>(i)] = v[static_cast<size_t>(i % 3)] + rng.uniform(-s, s);
    addTriangle(mesh, v);
  }
  return mesh;
}

std::set<Voxel> voxelSet(const Dag& dag) {
  std::set<Voxel> s;
  forEachVoxel(dag, [&](uint32_t x, uint32_t y, uint32_t z) { s.insert({x, y, z}); });
  return s;
}

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "lsvdag-test-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    ADD_FAILURE() << "mkdtemp failed for " << pattern;
  }
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string TempDir::file(const std::string& name) const { return path_ + "/" + name; }

std::string TempDir::write(const std::string& name, const std::string& bytes) const {
  const std::string p = file(name);
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_TRUE(out.good()) << "cannot write " << p;
  return p;
}

Dag emptyDag(int levels) {
  Dag d;
  d.levels = levels;
  d.interior.resize(static_cast<size_t>(levels - 2));
  return d;
}

void appendNode(Dag& d, int height, uint8_t mask, std::vector<uint32_t> kids) {
  d.level(height).append(mask, kids.data());
}

Dag handDag() {
  Dag d = emptyDag(4);
  d.leaves = {0xff, 0x0100000000000001ULL};
  appendNode(d, 3, 0x03, {0, 1});
  appendNode(d, 3, 0x80, {0});
  appendNode(d, 4, 0x11, {0, 1});
  return d;
}

}  // namespace lsvdag::testing
