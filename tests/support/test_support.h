// Shared helpers for the liblsvdag test suites.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "lsvdag/build.h"
#include "lsvdag/dag.h"
#include "lsvdag/mesh.h"

namespace lsvdag::testing {

/// Whether this is a build under AddressSanitizer (gcc or clang), which runs
/// about ten times slower: the tests with the largest matrices try fewer
/// cases there, the release run tries them all.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

using Voxel = std::array<uint32_t, 3>;

/// Morton code with x in the lowest bit of each triple, bit by bit (written
/// apart from the library's own encoder).
uint64_t morton(uint32_t x, uint32_t y, uint32_t z);
Voxel unmorton(uint64_t code);

/// Morton codes of `voxels`, sorted, without duplicates.
std::vector<uint64_t> sortedMorton(const std::vector<Voxel>& voxels);

/// The Morton codes forEachVoxel() visits, in visit order.
std::vector<uint64_t> visitedMorton(const Dag& dag);

/// Equal sets of Morton codes; on failure, lists the first differences as coordinates.
::testing::AssertionResult sameVoxels(const std::vector<uint64_t>& expected,
                                      const std::vector<uint64_t>& actual);

/// Every array of the two Dags equal (levels, transform, leaves, interior).
::testing::AssertionResult identicalDags(const Dag& a, const Dag& b);

/// A deterministic generator (splitmix64), the same on every platform.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next();
  /// Uniform in [0, n), n > 0.
  uint32_t below(uint32_t n);
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi);

 private:
  uint64_t state_;
};

/// `scattered` random voxels, four solid boxes (many equal subtrees) and a
/// lattice across the middle of a 2^levels cube.
std::vector<Voxel> boxesAndLattice(int levels, uint64_t seed, size_t scattered);

/// Builds a Dag from a voxel list; fails the test on error.
Dag buildFromVoxels(int levels, const std::vector<Voxel>& voxels, const BuildOptions& options = {});

/// Builds a Dag from a mesh; fails the test on error.
Dag buildFromMesh(const TriangleMesh& mesh, int levels, const MeshFit& fit,
                  const BuildOptions& options = {});

/// The same, with the build's statistics.
BuildResult buildResultFromVoxels(int levels, const std::vector<Voxel>& voxels,
                                  const BuildOptions& options = {});
BuildResult buildResultFromMesh(const TriangleMesh& mesh, int levels, const MeshFit& fit,
                                const BuildOptions& options = {});

/// A fit onto the world box [lo, hi]^3.
MeshFit cubeFit(double lo, double hi);

/// Appends a triangle with its own three vertices.
void addTriangle(TriangleMesh& mesh, const std::array<double, 9>& v);

/// A Dag of `levels` levels with no nodes, for building one by hand.
Dag emptyDag(int levels);
/// Appends an interior node of `height` with `mask` and children `kids`.
void appendNode(Dag& d, int height, uint8_t mask, std::vector<uint32_t> kids);
/// A canonical L = 4 Dag, made by hand, with leaves A = 0xff (block 0 full:
/// voxels {0,1}^3) and B = 0x0100000000000001 (voxels (0,0,0) and (2,2,2)):
///   root (h4): mask 0x11 -> octant 0: n0, octant 4: n1
///   n0 (h3): mask 0x03 -> octant 0: A, octant 1: B
///   n1 (h3): mask 0x80 -> octant 7: A
Dag handDag();

/// `triangles` random triangles in about [0,128]^3: every fourth one large
/// (edges up to 128), the rest small (up to 12), so they cross chunks.
TriangleMesh randomMesh(uint64_t seed, int triangles);

/// The set voxels of a Dag, expanded (small scenes only).
std::set<Voxel> voxelSet(const Dag& dag);

/// A fresh directory under the system temp dir, removed with its contents.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  /// path()/name
  std::string file(const std::string& name) const;
  /// Writes `bytes` to path()/name and returns the path.
  std::string write(const std::string& name, const std::string& bytes) const;

 private:
  std::string path_;
};

}  // namespace lsvdag::testing
