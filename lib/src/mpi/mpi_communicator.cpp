#include "lsvdag/mpi.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace lsvdag {
namespace {

// MPI counts are ints: messages go in pieces of at most 1 GiB.
constexpr uint64_t kPiece = uint64_t{1} << 30;

Status check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return Status::ok();
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(rc, text, &length);
  return ioError(std::string("MPI ") + what + " failed: " + std::string(text, length));
}

// Posts the pieces of `n` bytes at `data` to or from `peer` (non-blocking).
void postPieces(bool sending, uint8_t* data, uint64_t n, int peer, MPI_Comm comm,
                std::vector<MPI_Request>& requests) {
  for (uint64_t at = 0; at < n; at += kPiece) {
    const int count = static_cast<int>(std::min(kPiece, n - at));
    MPI_Request r;
    if (sending) {
      MPI_Isend(data + at, count, MPI_BYTE, peer, 0, comm, &r);
    } else {
      MPI_Irecv(data + at, count, MPI_BYTE, peer, 0, comm, &r);
    }
    requests.push_back(r);
  }
}

Status waitAll(std::vector<MPI_Request>& requests) {
  if (requests.empty()) return Status::ok();
  const int rc =
      MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  requests.clear();
  return check(rc, "wait");
}

}  // namespace

MpiCommunicator::MpiCommunicator(MPI_Comm comm) {
  MPI_Comm_dup(comm, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

MpiCommunicator::~MpiCommunicator() { MPI_Comm_free(&comm_); }

Status MpiCommunicator::exchange(const std::vector<uint8_t>& send,
                                 const std::vector<uint64_t>& sendCounts,
                                 std::vector<uint8_t>& recv, std::vector<uint64_t>& recvCounts) {
  ++calls_;
  const size_t n = static_cast<size_t>(size_);
  if (sendCounts.size() != n) return invalidArgument("exchange: one count per rank is needed");
  std::vector<uint64_t> sendAt(n + 1, 0);
  for (size_t j = 0; j < n; ++j) sendAt[j + 1] = sendAt[j] + sendCounts[j];
  if (sendAt[n] != send.size()) return invalidArgument("exchange: counts do not add up");
  recvCounts.assign(n, 0);
  LSVDAG_RETURN_IF_ERROR(check(
      MPI_Alltoall(sendCounts.data(), 1, MPI_UINT64_T, recvCounts.data(), 1, MPI_UINT64_T, comm_),
      "all-to-all of counts"));
  std::vector<uint64_t> recvAt(n + 1, 0);
  for (size_t j = 0; j < n; ++j) recvAt[j + 1] = recvAt[j] + recvCounts[j];
  recv.resize(recvAt[n]);
  uint8_t* out = const_cast<uint8_t*>(send.data());  // MPI's C API takes non-const buffers
  std::vector<MPI_Request> requests;
  // One peer pair per step (this rank + k, this rank - k), to keep the
  // number of messages in flight small.
  for (int k = 0; k < size_; ++k) {
    const size_t to = static_cast<size_t>((rank_ + k) % size_);
    const size_t from = static_cast<size_t>((rank_ - k + size_) % size_);
    if (k == 0) {
      if (sendCounts[to] != 0)
        std::memcpy(recv.data() + recvAt[from], send.data() + sendAt[to], sendCounts[to]);
      continue;
    }
    postPieces(false, recv.data() + recvAt[from], recvCounts[from], static_cast<int>(from), comm_,
               requests);
    postPieces(true, out + sendAt[to], sendCounts[to], static_cast<int>(to), comm_, requests);
    LSVDAG_RETURN_IF_ERROR(waitAll(requests));
  }
  return Status::ok();
}

Status MpiCommunicator::gather(int root, const std::vector<uint8_t>& send,
                               std::vector<uint8_t>& recv, std::vector<uint64_t>& recvCounts) {
  ++calls_;
  recv.clear();
  recvCounts.clear();
  uint64_t mine = send.size();
  std::vector<uint64_t> counts(static_cast<size_t>(size_), 0);
  LSVDAG_RETURN_IF_ERROR(check(
      MPI_Gather(&mine, 1, MPI_UINT64_T, counts.data(), 1, MPI_UINT64_T, root, comm_), "gather"));
  std::vector<MPI_Request> requests;
  if (rank_ != root) {
    postPieces(true, const_cast<uint8_t*>(send.data()), mine, root, comm_, requests);
    return waitAll(requests);
  }
  uint64_t total = 0;
  for (uint64_t c : counts) total += c;
  recv.resize(total);
  uint64_t at = 0;
  for (int j = 0; j < size_; ++j) {
    const uint64_t c = counts[static_cast<size_t>(j)];
    if (j == rank_) {
      if (c != 0) std::memcpy(recv.data() + at, send.data(), c);
    } else {
      postPieces(false, recv.data() + at, c, j, comm_, requests);
    }
    at += c;
  }
  recvCounts = std::move(counts);
  return waitAll(requests);
}

Status MpiCommunicator::allGather(const std::vector<uint8_t>& send, std::vector<uint8_t>& recv,
                                  std::vector<uint64_t>& recvCounts) {
  LSVDAG_RETURN_IF_ERROR(gather(0, send, recv, recvCounts));
  recvCounts.resize(static_cast<size_t>(size_));
  LSVDAG_RETURN_IF_ERROR(
      check(MPI_Bcast(recvCounts.data(), size_, MPI_UINT64_T, 0, comm_), "broadcast of counts"));
  uint64_t total = 0;
  for (uint64_t c : recvCounts) total += c;
  recv.resize(total);
  for (uint64_t at = 0; at < total; at += kPiece) {
    const int count = static_cast<int>(std::min(kPiece, total - at));
    LSVDAG_RETURN_IF_ERROR(
        check(MPI_Bcast(recv.data() + at, count, MPI_BYTE, 0, comm_), "broadcast"));
  }
  return Status::ok();
}

}  // namespace lsvdag
