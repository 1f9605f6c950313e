// A minimal parallel loop for the library's data-parallel steps. Work is
// handed out in blocks from an atomic counter; callers write results into
// slots indexed by block or item, so output never depends on scheduling.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace lsvdag::detail {

/// Threads to use for a request of `threads` (0: the hardware concurrency).
inline int resolveThreads(int threads) {
  if (threads > 0) return threads;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Calls body(worker, begin, end) for consecutive blocks [begin, end) of
/// [0, n), each at most `block` long, on up to `threads` threads (the
/// caller's included); `worker` in [0, threads) names the thread, so that a
/// body can keep scratch space per worker. An exception `body` throws (an
/// allocation that fails) stops the work and is rethrown here.
template <class Body>
void parallelBlocksOnWorkers(size_t n, size_t block, int threads, const Body& body) {
  if (n == 0) return;
  block = std::max<size_t>(block, 1);
  const size_t blocks = (n + block - 1) / block;
  const size_t workers = std::min<size_t>(static_cast<size_t>(std::max(threads, 1)), blocks);
  if (workers <= 1) {
    for (size_t b = 0; b < blocks; ++b) body(size_t{0}, b * block, std::min(n, (b + 1) * block));
    return;
  }
  std::atomic<size_t> next{0};
  // An exception (an allocation that fails) stops the handing out of blocks
  // and is rethrown on the caller's thread once every worker has stopped.
  std::mutex failedMutex;
  std::exception_ptr failed;
  auto work = [&](size_t worker) {
    try {
      for (;;) {
        const size_t b = next.fetch_add(1, std::memory_order_relaxed);
        if (b >= blocks) return;
        body(worker, b * block, std::min(n, (b + 1) * block));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failedMutex);
      if (!failed) failed = std::current_exception();
      next.store(blocks, std::memory_order_relaxed);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  try {
    for (size_t t = 1; t < workers; ++t) pool.emplace_back(work, t);
  } catch (...) {  // no thread could be started: the ones that were finish the work
  }
  work(0);
  for (std::thread& t : pool) t.join();
  if (failed) std::rethrow_exception(failed);
}

/// Calls body(begin, end) for consecutive blocks [begin, end) of [0, n), each
/// at most `block` long, on up to `threads` threads (the caller's included).
/// `body` must not throw.
template <class Body>
void parallelBlocks(size_t n, size_t block, int threads, const Body& body) {
  parallelBlocksOnWorkers(n, block, threads,
                          [&](size_t, size_t begin, size_t end) { body(begin, end); });
}

}  // namespace lsvdag::detail
