// Markov clustering of one island: hand-checked graphs, an independent plain
// reference on tiny graphs, dense vs sparse arithmetic, determinism, a large island.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <utility>

#include "lossy/markov_clustering.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

using detail::markovClusters;
using detail::MclOptions;
using detail::WeightedEdge;
using Edges = std::vector<WeightedEdge>;
using Clusters = std::vector<uint32_t>;

uint32_t clusterCount(const Clusters& c) {
  return c.empty() ? 0 : *std::max_element(c.begin(), c.end()) + 1;
}

MclOptions denseOnly(MclOptions o = {}) {
  o.denseLimit = 1000;
  return o;
}

MclOptions sparseOnly(MclOptions o = {}) {
  o.denseLimit = 0;
  return o;
}

Edges clique(uint32_t first, uint32_t size, double w = 1.0) {
  Edges e;
  for (uint32_t a = first; a < first + size; ++a) {
    for (uint32_t b = a + 1; b < first + size; ++b) e.push_back({a, b, w});
  }
  return e;
}

Edges chain(uint32_t n, double w = 1.0) {
  Edges e;
  for (uint32_t i = 0; i + 1 < n; ++i) e.push_back({i, i + 1, w});
  return e;
}

Edges ring(uint32_t n) {
  Edges e = chain(n);
  e.push_back({n - 1, 0, 1.0});
  return e;
}

Edges twoCliques() {
  Edges e = clique(0, 5);
  const Edges b = clique(5, 5);
  e.insert(e.end(), b.begin(), b.end());
  e.push_back({4, 5, 1.0});
  return e;
}

// A partition of 0..n-1 numbered 0, 1, 2, ... in order of lowest member.
::testing::AssertionResult validClusters(uint32_t n, const Clusters& c) {
  if (c.size() != n) return ::testing::AssertionFailure() << "size " << c.size() << " != " << n;
  uint32_t next = 0;
  for (uint32_t i = 0; i < n; ++i) {
    if (c[i] > next) return ::testing::AssertionFailure() << "node " << i << " opens " << c[i];
    if (c[i] == next) ++next;
  }
  return ::testing::AssertionSuccess();
}

// Clusters whose members are not connected through the input edges inside
// the cluster. MCL does not promise connected clusters: a leaf hanging off a
// node v by a weak edge flows through v to v's strongest neighbour's
// attractor, while v itself may settle on another attractor.
uint32_t disconnectedClusters(uint32_t n, const Edges& edges, const Clusters& c) {
  std::vector<std::vector<uint32_t>> adj(n);
  for (const WeightedEdge& e : edges) {
    if (c[e.a] != c[e.b]) continue;
    adj[e.a].push_back(e.b);
    adj[e.b].push_back(e.a);
  }
  std::vector<char> seen(n, 0), clusterSeen(clusterCount(c), 0), counted(clusterCount(c), 0);
  uint32_t disconnected = 0;
  for (uint32_t s = 0; s < n; ++s) {
    if (seen[s]) continue;
    if (clusterSeen[c[s]] && !counted[c[s]]) {
      counted[c[s]] = 1;
      ++disconnected;
    }
    clusterSeen[c[s]] = 1;
    std::queue<uint32_t> q;
    q.push(s);
    seen[s] = 1;
    while (!q.empty()) {
      const uint32_t u = q.front();
      q.pop();
      for (const uint32_t v : adj[u]) {
        if (!seen[v]) {
          seen[v] = 1;
          q.push(v);
        }
      }
    }
  }
  return disconnected;
}

// Every cluster of a chain 0-1-...-(n-1) is a run of consecutive nodes.
bool contiguousRuns(const Clusters& c) {
  for (size_t i = 1; i < c.size(); ++i) {
    if (c[i] != c[i - 1] && c[i] != c[i - 1] + 1) return false;
  }
  return true;
}

// A connected graph: a random tree over a random labelling plus extra edges,
// weights in (0, 1].
Edges randomConnected(Rng& rng, uint32_t n, uint32_t extra) {
  std::vector<uint32_t> label(n);
  std::iota(label.begin(), label.end(), 0u);
  for (uint32_t i = n; i > 1; --i) std::swap(label[i - 1], label[rng.below(i)]);
  Edges e;
  for (uint32_t i = 1; i < n; ++i) {
    e.push_back({label[i], label[rng.below(i)], 1.0 - rng.uniform(0.0, 1.0)});
  }
  for (uint32_t x = 0; x < extra; ++x) {
    const uint32_t a = rng.below(n), b = rng.below(n);
    if (a != b) e.push_back({a, b, 1.0 - rng.uniform(0.0, 1.0)});
  }
  return e;
}

// ---------------------------------------------------------------------------
// Reference: the specification written out plainly on a row-major n×n array,
// apart from the library's code. M[i][j] is column j's entry in row i.
using Matrix = std::vector<std::vector<double>>;

Clusters referenceClusters(uint32_t n, const Edges& edges, const MclOptions& o) {
  Matrix m(n, std::vector<double>(n, 0.0));
  for (const WeightedEdge& e : edges) {
    m[e.a][e.b] = std::max(m[e.a][e.b], e.weight);
    m[e.b][e.a] = std::max(m[e.b][e.a], e.weight);
  }
  for (uint32_t j = 0; j < n; ++j) {
    double loop = 0;
    for (uint32_t i = 0; i < n; ++i) {
      if (i != j) loop = std::max(loop, m[i][j]);
    }
    m[j][j] = loop > 0 ? loop : 1.0;
  }
  auto normaliseColumn = [&](Matrix& x, uint32_t j) {
    double sum = 0;
    for (uint32_t i = 0; i < n; ++i) sum += x[i][j];
    for (uint32_t i = 0; i < n; ++i) x[i][j] /= sum;
  };
  for (uint32_t j = 0; j < n; ++j) normaliseColumn(m, j);

  for (int iteration = 0; iteration < o.maxIterations; ++iteration) {
    Matrix p(n, std::vector<double>(n, 0.0));
    for (uint32_t i = 0; i < n; ++i) {
      for (uint32_t j = 0; j < n; ++j) {
        for (uint32_t k = 0; k < n; ++k) p[i][j] += m[i][k] * m[k][j];
      }
    }
    double chaos = 0;
    for (uint32_t j = 0; j < n; ++j) {
      double largest = 0, squares = 0;
      for (uint32_t i = 0; i < n; ++i) {
        largest = std::max(largest, p[i][j]);
        squares += p[i][j] * p[i][j];
      }
      // (value, row), best first: larger value, then lower row.
      std::vector<std::pair<double, uint32_t>> all, kept;
      for (uint32_t i = 0; i < n; ++i) {
        if (p[i][j] > 0) all.push_back({p[i][j], i});
      }
      auto better = [](const std::pair<double, uint32_t>& a, const std::pair<double, uint32_t>& b) {
        return a.first > b.first || (a.first == b.first && a.second < b.second);
      };
      std::sort(all.begin(), all.end(), better);
      for (const auto& v : all) {
        if (v.first >= o.pruneThreshold && kept.size() < o.maxPerColumn) kept.push_back(v);
      }
      if (kept.empty()) kept.push_back(all.front());
      for (uint32_t i = 0; i < n; ++i) p[i][j] = 0;
      for (const auto& v : kept) p[v.second][j] = v.first;
      normaliseColumn(p, j);
      for (uint32_t i = 0; i < n; ++i) p[i][j] = std::pow(p[i][j], o.inflation);
      normaliseColumn(p, j);
      // As mcl does: chaos of the expanded column times the entries kept.
      chaos = std::max(chaos, (largest - squares) * static_cast<double>(kept.size()));
    }
    m = p;
    if (chaos < o.convergence) break;
  }

  const double eps = detail::kMclPresentEpsilon;
  std::vector<char> attractor(n);
  for (uint32_t j = 0; j < n; ++j) attractor[j] = m[j][j] > eps;
  // Components among attractors, by breadth-first search from the lowest id.
  std::vector<int> component(n, -1);
  int components = 0;
  for (uint32_t s = 0; s < n; ++s) {
    if (!attractor[s] || component[s] >= 0) continue;
    std::queue<uint32_t> q;
    q.push(s);
    component[s] = components;
    while (!q.empty()) {
      const uint32_t u = q.front();
      q.pop();
      for (uint32_t v = 0; v < n; ++v) {
        if (attractor[v] && component[v] < 0 && (m[u][v] > eps || m[v][u] > eps)) {
          component[v] = components;
          q.push(v);
        }
      }
    }
    ++components;
  }
  // Components numbered in order of their lowest attractor; others join the
  // lowest-numbered one they flow to, or stand alone.
  std::vector<int> key(n);
  for (uint32_t j = 0; j < n; ++j) {
    if (attractor[j]) {
      key[j] = component[j];
      continue;
    }
    int best = -1;
    for (uint32_t i = 0; i < n; ++i) {
      if (attractor[i] && m[i][j] > eps && (best < 0 || component[i] < best)) best = component[i];
    }
    key[j] = best >= 0 ? best : components + static_cast<int>(j);
  }
  std::vector<int> keys;
  Clusters out(n);
  for (uint32_t j = 0; j < n; ++j) {
    auto it = std::find(keys.begin(), keys.end(), key[j]);
    if (it == keys.end()) it = keys.insert(keys.end(), key[j]);
    out[j] = static_cast<uint32_t>(it - keys.begin());
  }
  return out;
}

// ---------------------------------------------------------------------------

TEST(MarkovClusters, TwoFiveCliquesJoinedByOneEdgeAreTwoClusters) {
  const Clusters expected{0, 0, 0, 0, 0, 1, 1, 1, 1, 1};
  EXPECT_EQ(markovClusters(10, twoCliques()), expected);
  EXPECT_EQ(markovClusters(10, twoCliques(), sparseOnly()), expected);
  EXPECT_EQ(referenceClusters(10, twoCliques(), {}), expected);
}

TEST(MarkovClusters, StarIsOneCluster) {
  Edges star;
  for (uint32_t leaf = 1; leaf <= 6; ++leaf) star.push_back({0, leaf, 1.0});
  const Clusters expected(7, 0);
  EXPECT_EQ(markovClusters(7, star), expected);
  EXPECT_EQ(markovClusters(7, star, sparseOnly()), expected);
}

TEST(MarkovClusters, TinyIslands) {
  EXPECT_EQ(markovClusters(0, {}), Clusters{});
  EXPECT_EQ(markovClusters(1, {}), Clusters{0});
  EXPECT_EQ(markovClusters(1, {}, sparseOnly()), Clusters{0});
  EXPECT_EQ(markovClusters(2, chain(2)), (Clusters{0, 0}));
  EXPECT_EQ(markovClusters(2, chain(2, 0.01)), (Clusters{0, 0}));
  EXPECT_EQ(markovClusters(2, chain(2), sparseOnly()), (Clusters{0, 0}));
}

TEST(MarkovClusters, ChainOfTwelveSplitsIntoRuns) {
  // Observed (and what the plain reference gives): two halves, 0-5 and 6-11.
  const Clusters c = markovClusters(12, chain(12));
  EXPECT_TRUE(validClusters(12, c));
  EXPECT_TRUE(contiguousRuns(c));
  EXPECT_GE(clusterCount(c), 2u);
  std::vector<uint32_t> sizes(clusterCount(c), 0);
  for (const uint32_t x : c) ++sizes[x];
  for (const uint32_t s : sizes) EXPECT_GE(s, 2u);
  EXPECT_EQ(c, (Clusters{0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1}));
  EXPECT_EQ(c, referenceClusters(12, chain(12), {}));
  EXPECT_EQ(c, markovClusters(12, chain(12), sparseOnly()));
}

TEST(MarkovClusters, ChainsOfEveryLengthSplitIntoRuns) {
  for (const double r : {1.5, 2.0, 4.0}) {
    MclOptions o;
    o.inflation = r;
    for (uint32_t n = 2; n <= 30; ++n) {
      const Clusters c = markovClusters(n, chain(n), o);
      EXPECT_TRUE(validClusters(n, c)) << "n " << n << " r " << r;
      EXPECT_TRUE(contiguousRuns(c)) << "n " << n << " r " << r;
    }
  }
}

TEST(MarkovClusters, WeightsDecideWhereABridgeNodeGoes) {
  // Triangles {0,1,2} and {4,5,6}; node 3 bridges 2 and 4. It follows its
  // stronger edge; with equal edges the tie goes to the lower cluster.
  auto bridge = [](double w23, double w34) {
    Edges e = clique(0, 3);
    const Edges b = clique(4, 3);
    e.insert(e.end(), b.begin(), b.end());
    e.push_back({2, 3, w23});
    e.push_back({3, 4, w34});
    return e;
  };
  const Clusters toLeft{0, 0, 0, 0, 1, 1, 1}, toRight{0, 0, 0, 1, 1, 1, 1};
  EXPECT_EQ(markovClusters(7, bridge(0.05, 1.0)), toRight);
  EXPECT_EQ(markovClusters(7, bridge(1.0, 0.05)), toLeft);
  EXPECT_EQ(markovClusters(7, bridge(1.0, 1.0)), toLeft);
  EXPECT_EQ(markovClusters(7, bridge(0.05, 1.0), sparseOnly()), toRight);
  EXPECT_EQ(markovClusters(7, bridge(1.0, 0.05), sparseOnly()), toLeft);
}

TEST(MarkovClusters, AWeakLinkMovesTheCutOfAPath) {
  // Path 0-1-2-3-4: uniform weights cut it after node 2; a weak 1-2 edge
  // moves the cut there.
  Edges path = chain(5);
  EXPECT_EQ(markovClusters(5, path), (Clusters{0, 0, 0, 1, 1}));
  path[1].weight = 0.05;
  EXPECT_EQ(markovClusters(5, path), (Clusters{0, 0, 1, 1, 1}));
  EXPECT_EQ(markovClusters(5, path, sparseOnly()), (Clusters{0, 0, 1, 1, 1}));
}

TEST(MarkovClusters, HigherInflationNeverGivesFewerClusters) {
  // Observed counts at r = 1.5, 2, 4: two cliques 2, 2, 2; a 20-ring 1, 6, 20
  // (at r = 4 the self-loops win and every node keeps its own flow).
  const std::vector<double> rs{1.5, 2.0, 4.0};
  const std::vector<uint32_t> cliqueCounts{2, 2, 2}, ringCounts{1, 6, 20};
  uint32_t previousCliques = 0, previousRing = 0;
  for (size_t k = 0; k < rs.size(); ++k) {
    MclOptions o;
    o.inflation = rs[k];
    const Clusters a = markovClusters(10, twoCliques(), o);
    const Clusters b = markovClusters(20, ring(20), o);
    EXPECT_TRUE(validClusters(10, a));
    EXPECT_TRUE(validClusters(20, b));
    EXPECT_EQ(disconnectedClusters(20, ring(20), b), 0u);
    EXPECT_EQ(clusterCount(a), cliqueCounts[k]) << "r " << rs[k];
    EXPECT_EQ(clusterCount(b), ringCounts[k]) << "r " << rs[k];
    EXPECT_GE(clusterCount(a), previousCliques);
    EXPECT_GE(clusterCount(b), previousRing);
    previousCliques = clusterCount(a);
    previousRing = clusterCount(b);
    EXPECT_EQ(b, referenceClusters(20, ring(20), o)) << "r " << rs[k];
  }
}

TEST(MarkovClusters, DependsOnlyOnTheSetOfEdges) {
  Rng rng(7);
  for (const uint32_t n : {40u, 300u}) {
    const Edges edges = randomConnected(rng, n, n);
    const Clusters first = markovClusters(n, edges);
    EXPECT_EQ(markovClusters(n, edges), first);
    EXPECT_TRUE(validClusters(n, first));
    Edges shuffled = edges;
    for (size_t i = shuffled.size(); i > 1; --i) {
      std::swap(shuffled[i - 1], shuffled[rng.below(static_cast<uint32_t>(i))]);
    }
    for (WeightedEdge& e : shuffled) {
      if (rng.below(2)) std::swap(e.a, e.b);
    }
    EXPECT_EQ(markovClusters(n, shuffled), first);
    // A repeated edge keeps its larger weight.
    Edges repeated = shuffled;
    for (const WeightedEdge& e : edges) repeated.push_back({e.b, e.a, e.weight * 0.5});
    EXPECT_EQ(markovClusters(n, repeated), first);
    EXPECT_EQ(markovClusters(n, repeated, sparseOnly()), markovClusters(n, edges, sparseOnly()));
    EXPECT_EQ(markovClusters(n, repeated, denseOnly()), markovClusters(n, edges, denseOnly()));
  }
}

TEST(MarkovClusters, IgnoresMalformedEdges) {
  Edges edges = twoCliques();
  const Clusters expected = markovClusters(10, edges);
  edges.push_back({3, 3, 1.0});
  edges.push_back({2, 10, 1.0});
  edges.push_back({0, 9, 0.0});
  edges.push_back({1, 8, -1.0});
  EXPECT_EQ(markovClusters(10, edges), expected);
  EXPECT_EQ(markovClusters(10, edges, sparseOnly()), expected);
}

TEST(MarkovClusters, DenseAndSparseAgree) {
  Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const uint32_t n = 20 + rng.below(61);
    const Edges edges = randomConnected(rng, n, rng.below(3 * n));
    MclOptions o;
    // Some trials exercise the per-column cap and other inflations.
    if (trial % 4 == 1) o.maxPerColumn = 1 + rng.below(6);
    if (trial % 4 == 2) o.inflation = 1.3 + rng.uniform(0.0, 3.0);
    if (trial % 4 == 3) o.pruneThreshold = 0.02;
    const Clusters dense = markovClusters(n, edges, denseOnly(o));
    EXPECT_EQ(dense, markovClusters(n, edges, sparseOnly(o))) << "trial " << trial;
    EXPECT_TRUE(validClusters(n, dense)) << "trial " << trial;
  }
}

TEST(MarkovClusters, MatchesThePlainReferenceOnTinyGraphs) {
  Rng rng(23);
  int multiCluster = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const uint32_t n = 2 + rng.below(11);
    const Edges edges = randomConnected(rng, n, rng.below(2 * n));
    MclOptions o;
    if (trial % 4 == 1) o.maxPerColumn = 1 + rng.below(4);
    if (trial % 4 == 2) o.inflation = 1.3 + rng.uniform(0.0, 3.0);
    if (trial % 4 == 3) o.pruneThreshold = 0.05;
    const Clusters expected = referenceClusters(n, edges, o);
    EXPECT_EQ(markovClusters(n, edges, denseOnly(o)), expected) << "trial " << trial;
    EXPECT_EQ(markovClusters(n, edges, sparseOnly(o)), expected) << "trial " << trial;
    if (clusterCount(expected) > 1) ++multiCluster;
  }
  EXPECT_GT(multiCluster, 100);  // the comparison is not only over one-cluster answers
}

TEST(MarkovClusters, LargeSparseIslandFinishes) {
  // A 224 × 224 grid (50,176 nodes) with random weights.
  const uint32_t side = 224, n = side * side;
  Rng rng(3);
  Edges edges;
  for (uint32_t y = 0; y < side; ++y) {
    for (uint32_t x = 0; x < side; ++x) {
      const uint32_t id = y * side + x;
      if (x + 1 < side) edges.push_back({id, id + 1, 1.0 - rng.uniform(0.0, 0.999)});
      if (y + 1 < side) edges.push_back({id, id + side, 1.0 - rng.uniform(0.0, 0.999)});
    }
  }
  const Clusters c = markovClusters(n, edges);
  EXPECT_TRUE(validClusters(n, c));
  // Observed: 13,751 clusters, 29 of them not connected inside (see disconnectedClusters).
  EXPECT_GT(clusterCount(c), 1000u);
  EXPECT_LT(clusterCount(c), n / 2);
  EXPECT_LE(disconnectedClusters(n, edges, c), clusterCount(c) / 100);
}

}  // namespace
}  // namespace lsvdag::testing
