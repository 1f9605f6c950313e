#include "scenes.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "core/checksum.h"
#include "core/node_transform.h"

namespace lsvdag::test {

namespace {

// Appends the subtree of height h at corner (x0, y0, z0) holding `voxels`
// (all inside it, non-empty) and returns its id.
uint32_t build(Dag& dag, int h, const Voxel& corner, const std::vector<Voxel>& voxels) {
  if (h == kLeafHeight) {
    uint64_t word = 0;
    for (const Voxel& v : voxels) {
      const uint32_t x = v[0] - corner[0], y = v[1] - corner[1], z = v[2] - corner[2];
      const int block = static_cast<int>((x >> 1) | ((y >> 1) << 1) | ((z >> 1) << 2));
      const int octant = static_cast<int>((x & 1) | ((y & 1) << 1) | ((z & 1) << 2));
      word |= uint64_t{1} << (8 * block + octant);
    }
    dag.leaves.push_back(word);
    return static_cast<uint32_t>(dag.leaves.size() - 1);
  }
  const uint32_t half = 1u << (h - 1);
  std::vector<Voxel> parts[8];
  for (const Voxel& v : voxels) {
    const int o = static_cast<int>(((v[0] - corner[0]) >= half ? 1 : 0) |
                                   ((v[1] - corner[1]) >= half ? 2 : 0) |
                                   ((v[2] - corner[2]) >= half ? 4 : 0));
    parts[o].push_back(v);
  }
  uint8_t mask = 0;
  std::vector<uint32_t> kids;
  for (int o = 0; o < 8; ++o) {
    if (parts[o].empty()) continue;
    const Voxel c{corner[0] + ((o & 1) ? half : 0), corner[1] + ((o & 2) ? half : 0),
                  corner[2] + ((o & 4) ? half : 0)};
    kids.push_back(build(dag, h - 1, c, parts[o]));
    mask = static_cast<uint8_t>(mask | (1u << o));
  }
  InteriorLevel& lvl = dag.level(h);
  lvl.masks.push_back(mask);
  lvl.children.insert(lvl.children.end(), kids.begin(), kids.end());
  lvl.firstChild.push_back(static_cast<uint32_t>(lvl.children.size()));
  return lvl.nodeCount() - 1;
}

}  // namespace

Dag svoFromVoxels(int levels, std::vector<Voxel> voxels, const GridTransform& transform) {
  std::sort(voxels.begin(), voxels.end());
  voxels.erase(std::unique(voxels.begin(), voxels.end()), voxels.end());
  Dag dag;
  dag.levels = levels;
  dag.transform = transform;
  dag.interior.assign(static_cast<size_t>(levels - 2), InteriorLevel{});
  if (!voxels.empty()) build(dag, levels, Voxel{0, 0, 0}, voxels);
  return dag;
}

Dag dagFromVoxels(int levels, std::vector<Voxel> voxels, const GridTransform& transform) {
  return reduce(svoFromVoxels(levels, std::move(voxels), transform));
}

std::vector<Voxel> sortedVoxels(const Dag& dag) {
  std::vector<Voxel> out;
  forEachVoxel(dag, [&out](uint32_t x, uint32_t y, uint32_t z) { out.push_back({x, y, z}); });
  std::sort(out.begin(), out.end());
  return out;
}

uint64_t coordinateHash(std::vector<Voxel> voxels) {
  std::sort(voxels.begin(), voxels.end());
  std::vector<uint8_t> bytes;
  bytes.reserve(voxels.size() * 12);
  for (const Voxel& v : voxels) {
    for (uint32_t c : v) {
      for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<uint8_t>(c >> (8 * k)));
    }
  }
  return xxh64(bytes.data(), bytes.size());
}

bool sameDag(const Dag& a, const Dag& b) {
  if (a.levels != b.levels || a.leaves != b.leaves || a.interior.size() != b.interior.size()) {
    return false;
  }
  if (std::memcmp(a.transform.origin.data(), b.transform.origin.data(),
                  sizeof a.transform.origin) != 0 ||
      std::memcmp(&a.transform.voxelSize, &b.transform.voxelSize, sizeof(double)) != 0) {
    return false;
  }
  for (size_t i = 0; i < a.interior.size(); ++i) {
    if (a.interior[i].masks != b.interior[i].masks ||
        a.interior[i].firstChild != b.interior[i].firstChild ||
        a.interior[i].children != b.interior[i].children) {
      return false;
    }
  }
  return true;
}

std::vector<Voxel> singleVoxelScene() { return {{5, 2, 7}}; }

std::vector<Voxel> fewVoxelsScene() {
  return {{0, 0, 0}, {1, 0, 0}, {31, 31, 31}, {16, 3, 9}, {7, 30, 2}, {12, 12, 12}, {13, 12, 12}};
}

std::vector<Voxel> sierpinskiScene(int levels) {
  std::vector<Voxel> out;
  const uint32_t n = 1u << levels;
  for (uint32_t z = 0; z < n; ++z) {
    for (uint32_t y = 0; y < n; ++y) {
      for (uint32_t x = 0; x < n; ++x) {
        if ((x & y & z) == 0) out.push_back({x, y, z});
      }
    }
  }
  return out;
}

std::vector<Voxel> selfCopyScene(int levels, uint64_t seed, int transform) {
  const uint32_t half = 1u << (levels - 1), quarter = half / 2;
  std::vector<Voxel> shapes = sphereShellScene(levels - 1, half * 0.2, half * 0.35);
  const std::vector<Voxel> extra = randomScene(levels - 1, half * half / 2, seed);
  shapes.insert(shapes.end(), extra.begin(), extra.end());
  std::set<Voxel> out(shapes.begin(), shapes.end());
  const detail::NodeTransform t = detail::NodeTransform::fromIndex(transform);
  for (const Voxel& v : shapes) {
    Voxel c{v[0] >> 1, v[1] >> 1, v[2] >> 1};
    Voxel m{};
    for (int a = 0; a < 3; ++a) {
      const uint32_t q = c[static_cast<size_t>(t.sourceAxis(a))];
      m[static_cast<size_t>(a)] = t.reflects(a) ? quarter - 1 - q : q;
    }
    out.insert({half + m[0], half + m[1], half + m[2]});
  }
  return {out.begin(), out.end()};
}

std::vector<Voxel> sphereShellScene(int levels, double inner, double outer) {
  std::vector<Voxel> out;
  const uint32_t n = 1u << levels;
  const double c = n / 2.0;
  for (uint32_t z = 0; z < n; ++z) {
    for (uint32_t y = 0; y < n; ++y) {
      for (uint32_t x = 0; x < n; ++x) {
        const double dx = x + 0.5 - c, dy = y + 0.5 - c, dz = z + 0.5 - c;
        const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (r >= inner && r <= outer) out.push_back({x, y, z});
      }
    }
  }
  return out;
}

std::vector<Voxel> randomScene(int levels, size_t count, uint64_t seed) {
  std::vector<Voxel> out;
  uint64_t s = seed;
  auto next = [&s]() {  // splitmix64: the same sequence on every platform
    uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  const uint32_t mask = (1u << levels) - 1;
  for (size_t i = 0; i < count; ++i) {
    const uint64_t r = next();
    out.push_back({static_cast<uint32_t>(r) & mask, static_cast<uint32_t>(r >> 21) & mask,
                   static_cast<uint32_t>(r >> 42) & mask});
  }
  return out;
}

}  // namespace lsvdag::test
