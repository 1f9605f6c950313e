#include "support/thread_communicator.h"

#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

namespace lsvdag::testing {
namespace {

// What the ranks of one group share: each collective publishes every rank's
// buffers, waits for all, copies, and waits again before the next.
struct Group {
  explicit Group(int n) : size(n), sends(static_cast<size_t>(n)), counts(static_cast<size_t>(n)) {}

  void barrier() {
    std::unique_lock<std::mutex> lock(mu);
    const uint64_t generation = passed;
    if (++arrived == size) {
      arrived = 0;
      ++passed;
      cv.notify_all();
    } else {
      cv.wait(lock, [&] { return passed != generation; });
    }
  }

  int size;
  std::mutex mu;
  std::condition_variable cv;
  int arrived = 0;
  uint64_t passed = 0;
  std::vector<const std::vector<uint8_t>*> sends;
  std::vector<const std::vector<uint64_t>*> counts;
};

class ThreadCommunicator final : public Communicator {
 public:
  ThreadCommunicator(Group& g, int rank) : g_(g), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return g_.size; }

  Status exchange(const std::vector<uint8_t>& send, const std::vector<uint64_t>& sendCounts,
                  std::vector<uint8_t>& recv, std::vector<uint64_t>& recvCounts) override {
    const size_t me = static_cast<size_t>(rank_);
    g_.sends[me] = &send;
    g_.counts[me] = &sendCounts;
    g_.barrier();
    recv.clear();
    recvCounts.assign(static_cast<size_t>(g_.size), 0);
    for (size_t j = 0; j < recvCounts.size(); ++j) {
      const std::vector<uint64_t>& c = *g_.counts[j];
      uint64_t at = 0;
      for (size_t k = 0; k < me; ++k) at += c[k];
      recvCounts[j] = c[me];
      recv.insert(recv.end(), g_.sends[j]->begin() + static_cast<std::ptrdiff_t>(at),
                  g_.sends[j]->begin() + static_cast<std::ptrdiff_t>(at + c[me]));
    }
    g_.barrier();
    return Status::ok();
  }

  Status allGather(const std::vector<uint8_t>& send, std::vector<uint8_t>& recv,
                   std::vector<uint64_t>& recvCounts) override {
    return gatherTo(-1, send, recv, recvCounts);
  }

  Status gather(int root, const std::vector<uint8_t>& send, std::vector<uint8_t>& recv,
                std::vector<uint64_t>& recvCounts) override {
    return gatherTo(root, send, recv, recvCounts);
  }

 private:
  // root < 0: every rank receives.
  Status gatherTo(int root, const std::vector<uint8_t>& send, std::vector<uint8_t>& recv,
                  std::vector<uint64_t>& recvCounts) {
    g_.sends[static_cast<size_t>(rank_)] = &send;
    g_.barrier();
    recv.clear();
    recvCounts.clear();
    if (root < 0 || root == rank_) {
      for (const std::vector<uint8_t>* s : g_.sends) {
        recvCounts.push_back(s->size());
        recv.insert(recv.end(), s->begin(), s->end());
      }
    }
    g_.barrier();
    return Status::ok();
  }

  Group& g_;
  int rank_;
};

}  // namespace

void runOnRanks(int ranks, const std::function<void(Communicator&)>& fn) {
  Group group(ranks);
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      ThreadCommunicator comm(group, r);
      fn(comm);
    });
  }
  for (std::thread& t : threads) t.join();
}

}  // namespace lsvdag::testing
