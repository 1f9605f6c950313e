#include "lossy/markov_clustering.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace lsvdag::detail {
namespace {

struct Entry {
  uint32_t row;
  double value;
};

bool usable(const WeightedEdge& e, uint32_t n) {
  return e.a != e.b && e.a < n && e.b < n && e.weight > 0;
}

double inflate(double v, double r) { return r == 2.0 ? v * v : std::pow(v, r); }

// "a before b" in the order of pruning: larger value first, then lower row.
bool prunedBefore(const Entry& a, const Entry& b) {
  return a.value > b.value || (a.value == b.value && a.row < b.row);
}

// Steps b-e for one column of M·M: `col` holds its entries, rows ascending
// (values <= 0 count as absent). Leaves the finished column in `col` and
// returns its chaos. Both paths go through here, so they prune, normalise and
// inflate identically.
//
// Chaos is measured as mcl measures it (mcl/expand.c): max and Σ v² of the
// expanded column before pruning, times the entries kept. Measured after
// inflation instead, a column whose diagonal has grown to nearly 1 reads as
// converged after two or three rounds although M·M still spreads it again;
// the islands then stop far from the limit (a 20-ring at r = 4 came out as
// one cluster, fewer than at r = 2).
double finishColumn(std::vector<Entry>& col, const MclOptions& o, std::vector<Entry>& scratch) {
  // The largest entry, lowest row on ties (rows ascend): kept in every case.
  Entry best{0, 0};
  size_t kept = 0;
  double expandedSquares = 0;
  for (const Entry& e : col) {
    if (!(e.value > 0)) continue;
    if (e.value > best.value) best = e;
    if (e.value >= o.pruneThreshold) ++kept;
    expandedSquares += e.value * e.value;
  }
  if (!(best.value > 0)) {
    col.clear();
    return 0;
  }
  if (kept == 0) {
    col.assign(1, best);
  } else {
    const size_t limit = std::max<uint32_t>(o.maxPerColumn, 1);
    Entry cutoff{std::numeric_limits<uint32_t>::max(), 0};  // keeps everything that passes
    if (kept > limit) {
      scratch.clear();
      for (const Entry& e : col) {
        if (e.value > 0 && e.value >= o.pruneThreshold) scratch.push_back(e);
      }
      std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(limit - 1),
                       scratch.end(), prunedBefore);
      cutoff = scratch[limit - 1];
    }
    size_t out = 0;
    for (const Entry& e : col) {
      if (!(e.value > 0) || e.value < o.pruneThreshold) continue;
      if (kept > limit && prunedBefore(cutoff, e)) continue;
      col[out++] = e;
    }
    col.resize(out);
  }

  double sum = 0;
  for (const Entry& e : col) sum += e.value;
  double inflatedSum = 0;
  for (Entry& e : col) {
    e.value = inflate(e.value / sum, o.inflation);
    inflatedSum += e.value;
  }
  const double chaos = (best.value - expandedSquares) * static_cast<double>(col.size());
  if (!(inflatedSum > 0) || !std::isfinite(inflatedSum)) {
    // Every power underflowed (absurd inflation): the column is its largest entry.
    col.assign(1, Entry{best.row, 1.0});
    return chaos;
  }
  size_t out = 0;
  for (const Entry& e : col) {
    const double v = e.value / inflatedSum;
    if (v > 0) col[out++] = Entry{e.row, v};
  }
  col.resize(out);
  return chaos;
}

// Step 5, over any matrix: forEach(j, f) calls f(row, value) for column j's entries.
template <typename ForEach>
std::vector<uint32_t> readClusters(uint32_t n, ForEach forEach) {
  std::vector<char> attractor(n, 0);
  for (uint32_t j = 0; j < n; ++j) {
    forEach(j, [&](uint32_t i, double v) {
      if (i == j && v > kMclPresentEpsilon) attractor[j] = 1;
    });
  }
  std::vector<uint32_t> parent(n);
  for (uint32_t i = 0; i < n; ++i) parent[i] = i;
  auto find = [&](uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  for (uint32_t k = 0; k < n; ++k) {
    if (!attractor[k]) continue;
    forEach(k, [&](uint32_t i, double v) {
      if (i == k || !attractor[i] || !(v > kMclPresentEpsilon)) return;
      const uint32_t ri = find(i), rk = find(k);
      // The root is always the lowest id of its component.
      if (ri < rk) parent[rk] = ri;
      if (rk < ri) parent[ri] = rk;
    });
  }
  // label: the lowest attractor of the node's cluster; a node that flows to
  // no attractor is labelled by itself (never an attractor's id).
  std::vector<uint32_t> label(n);
  for (uint32_t j = 0; j < n; ++j) {
    if (attractor[j]) {
      label[j] = find(j);
      continue;
    }
    uint32_t best = j;
    bool found = false;
    forEach(j, [&](uint32_t i, double v) {
      if (!attractor[i] || !(v > kMclPresentEpsilon)) return;
      const uint32_t r = find(i);
      if (!found || r < best) best = r;
      found = true;
    });
    label[j] = best;
  }
  std::vector<uint32_t> number(n, std::numeric_limits<uint32_t>::max());
  std::vector<uint32_t> cluster(n);
  uint32_t next = 0;
  for (uint32_t j = 0; j < n; ++j) {
    uint32_t& id = number[label[j]];
    if (id == std::numeric_limits<uint32_t>::max()) id = next++;
    cluster[j] = id;
  }
  return cluster;
}

// out += f · src, the inner loop of dense expansion. Each element is one
// multiply and one add in the same order in every version (no fused
// multiply-add), so the wider versions give bit-identical results.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
void addScaled(double* __restrict out, const double* __restrict src, double f, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) out[i] += f * src[i];
}

std::vector<uint32_t> denseClusters(uint32_t n, const std::vector<WeightedEdge>& edges,
                                    const MclOptions& o) {
  const size_t nn = size_t{n} * n;
  // Column-major: m[j * n + i] is M[i][j]. One allocation for both matrices.
  std::vector<double> storage(2 * nn, 0.0);
  double* m = storage.data();
  double* next = storage.data() + nn;
  for (const WeightedEdge& e : edges) {
    if (!usable(e, n)) continue;
    double& ab = m[size_t{e.b} * n + e.a];
    double& ba = m[size_t{e.a} * n + e.b];
    ab = std::max(ab, e.weight);
    ba = std::max(ba, e.weight);
  }
  for (uint32_t j = 0; j < n; ++j) {
    double* c = m + size_t{j} * n;
    double loop = 0;
    for (uint32_t i = 0; i < n; ++i) loop = std::max(loop, c[i]);
    c[j] = loop > 0 ? loop : 1.0;
    double sum = 0;
    for (uint32_t i = 0; i < n; ++i) sum += c[i];
    for (uint32_t i = 0; i < n; ++i) c[i] /= sum;
  }

  std::vector<Entry> col, scratch;
  col.reserve(n);
  for (int iteration = 0; iteration < o.maxIterations; ++iteration) {
    double chaos = 0;
    for (uint32_t j = 0; j < n; ++j) {
      double* out = next + size_t{j} * n;
      std::fill(out, out + n, 0.0);
      const double* in = m + size_t{j} * n;
      for (uint32_t k = 0; k < n; ++k) {
        const double f = in[k];
        if (f == 0) continue;
        addScaled(out, m + size_t{k} * n, f, n);
      }
      col.clear();
      for (uint32_t i = 0; i < n; ++i) {
        if (out[i] != 0) col.push_back(Entry{i, out[i]});
      }
      chaos = std::max(chaos, finishColumn(col, o, scratch));
      std::fill(out, out + n, 0.0);
      for (const Entry& e : col) out[e.row] = e.value;
    }
    std::swap(m, next);
    if (chaos < o.convergence) break;
  }
  return readClusters(n, [&](uint32_t j, auto&& f) {
    const double* c = m + size_t{j} * n;
    for (uint32_t i = 0; i < n; ++i) {
      if (c[i] != 0) f(i, c[i]);
    }
  });
}

// Compressed columns: column j is rows/values [start[j], start[j + 1]), rows ascending.
struct Columns {
  std::vector<size_t> start;
  std::vector<uint32_t> rows;
  std::vector<double> values;
};

std::vector<uint32_t> sparseClusters(uint32_t n, const std::vector<WeightedEdge>& edges,
                                     const MclOptions& o) {
  Columns m;
  {
    // Bucket both directions of every edge by column, then sort each column by row.
    std::vector<size_t> count(size_t{n} + 1, 0);
    for (const WeightedEdge& e : edges) {
      if (!usable(e, n)) continue;
      ++count[e.a];
      ++count[e.b];
    }
    std::vector<size_t> fill(size_t{n} + 1, 0);
    for (uint32_t j = 0; j < n; ++j) fill[j + 1] = fill[j] + count[j];
    std::vector<Entry> raw(fill[n]);
    std::vector<size_t> pos(fill.begin(), fill.end() - 1);
    for (const WeightedEdge& e : edges) {
      if (!usable(e, n)) continue;
      raw[pos[e.a]++] = Entry{e.b, e.weight};
      raw[pos[e.b]++] = Entry{e.a, e.weight};
    }
    m.start.assign(size_t{n} + 1, 0);
    m.rows.reserve(raw.size() + n);
    m.values.reserve(raw.size() + n);
    for (uint32_t j = 0; j < n; ++j) {
      auto first = raw.begin() + static_cast<std::ptrdiff_t>(fill[j]);
      auto last = raw.begin() + static_cast<std::ptrdiff_t>(fill[j + 1]);
      // Duplicates keep the larger weight, whatever the edge order: sort by
      // (row, weight descending) and keep each row's first.
      std::sort(first, last, [](const Entry& a, const Entry& b) {
        return a.row < b.row || (a.row == b.row && a.value > b.value);
      });
      double loop = 0;
      for (auto it = first; it != last; ++it) loop = std::max(loop, it->value);
      if (!(loop > 0)) loop = 1.0;
      const size_t begin = m.rows.size();
      bool loopPlaced = false;
      for (auto it = first; it != last; ++it) {
        if (it != first && it->row == (it - 1)->row) continue;
        if (!loopPlaced && it->row > j) {
          m.rows.push_back(j);
          m.values.push_back(loop);
          loopPlaced = true;
        }
        m.rows.push_back(it->row);
        m.values.push_back(it->value);
      }
      if (!loopPlaced) {
        m.rows.push_back(j);
        m.values.push_back(loop);
      }
      double sum = 0;
      for (size_t p = begin; p < m.rows.size(); ++p) sum += m.values[p];
      for (size_t p = begin; p < m.rows.size(); ++p) m.values[p] /= sum;
      m.start[j + 1] = m.rows.size();
    }
  }

  Columns next;
  next.start.assign(size_t{n} + 1, 0);
  std::vector<double> acc(n, 0.0);
  std::vector<char> touched(n, 0);
  // Room for one write past the rows found: the append below is branch-free.
  std::vector<uint32_t> touchedRows(size_t{n} + 1);
  std::vector<Entry> col, scratch;
  for (int iteration = 0; iteration < o.maxIterations; ++iteration) {
    next.rows.clear();
    next.values.clear();
    const uint32_t* rows = m.rows.data();
    const double* values = m.values.data();
    uint32_t* found = touchedRows.data();
    double chaos = 0;
    for (uint32_t j = 0; j < n; ++j) {
      size_t count = 0;
      // Column j of M·M = Σ_k M[k][j] · column k, k ascending (the dense order).
      for (size_t p = m.start[j]; p < m.start[j + 1]; ++p) {
        const double f = values[p];
        const uint32_t k = rows[p];
        for (size_t q = m.start[k]; q < m.start[k + 1]; ++q) {
          const uint32_t i = rows[q];
          found[count] = i;
          count += !touched[i];
          touched[i] = 1;
          acc[i] += f * values[q];
        }
      }
      std::sort(found, found + count);
      col.clear();
      for (size_t t = 0; t < count; ++t) {
        const uint32_t i = found[t];
        col.push_back(Entry{i, acc[i]});
        acc[i] = 0;
        touched[i] = 0;
      }
      chaos = std::max(chaos, finishColumn(col, o, scratch));
      for (const Entry& e : col) {
        next.rows.push_back(e.row);
        next.values.push_back(e.value);
      }
      next.start[j + 1] = next.rows.size();
    }
    std::swap(m, next);
    if (chaos < o.convergence) break;
  }
  return readClusters(n, [&](uint32_t j, auto&& f) {
    for (size_t p = m.start[j]; p < m.start[j + 1]; ++p) f(m.rows[p], m.values[p]);
  });
}

}  // namespace

std::vector<uint32_t> markovClusters(uint32_t n, const std::vector<WeightedEdge>& edges,
                                     const MclOptions& options) {
  if (n == 0) return {};
  if (n == 1) return {0};
  return n <= options.denseLimit ? denseClusters(n, edges, options)
                                 : sparseClusters(n, edges, options);
}

}  // namespace lsvdag::detail
