#include "core/collectives.h"

#include <string>

namespace lsvdag::detail {

Status agree(Communicator& comm, const Status& local) {
  std::vector<uint8_t> mine, all;
  if (!local.isOk()) {
    const uint32_t code = static_cast<uint32_t>(local.code());
    const std::string& message = local.message();
    mine.resize(sizeof code + message.size());
    std::memcpy(mine.data(), &code, sizeof code);
    if (!message.empty()) std::memcpy(mine.data() + sizeof code, message.data(), message.size());
  }
  std::vector<uint64_t> counts;
  LSVDAG_RETURN_IF_ERROR(comm.allGather(mine, all, counts));
  size_t at = 0;
  for (size_t j = 0; j < counts.size(); ++j) {
    if (counts[j] == 0) continue;
    if (counts[j] < sizeof(uint32_t) || at + counts[j] > all.size())
      return internalError("rank " + std::to_string(j) + " sent a partial status");
    uint32_t code = 0;
    std::memcpy(&code, all.data() + at, sizeof code);
    std::string message(reinterpret_cast<const char*>(all.data() + at + sizeof code),
                        counts[j] - sizeof code);
    if (counts.size() > 1) message = "rank " + std::to_string(j) + ": " + message;
    return Status(static_cast<StatusCode>(code), std::move(message));
  }
  return Status::ok();
}

Result<std::vector<uint64_t>> gatherValues(Communicator& comm,
                                           const std::vector<uint64_t>& values) {
  std::vector<uint8_t> mine(values.size() * sizeof(uint64_t)), all;
  if (!values.empty()) std::memcpy(mine.data(), values.data(), mine.size());
  std::vector<uint64_t> counts;
  LSVDAG_RETURN_IF_ERROR(comm.allGather(mine, all, counts));
  if (all.size() != mine.size() * static_cast<size_t>(comm.size()))
    return internalError("ranks gathered different numbers of values");
  std::vector<uint64_t> gathered(all.size() / sizeof(uint64_t));
  if (!all.empty()) std::memcpy(gathered.data(), all.data(), all.size());
  return gathered;
}

Result<std::vector<uint64_t>> sumOverRanks(Communicator& comm,
                                           const std::vector<uint64_t>& values) {
  LSVDAG_ASSIGN_OR_RETURN(const std::vector<uint64_t> gathered, gatherValues(comm, values));
  std::vector<uint64_t> sum(values.size(), 0);
  for (size_t i = 0; i < gathered.size(); ++i) sum[i % values.size()] += gathered[i];
  return sum;
}

Status broadcastFromRoot(Communicator& comm, std::vector<uint8_t>& bytes, uint64_t& sent) {
  const bool root = comm.rank() == 0;
  if (!root) bytes.clear();
  std::vector<uint8_t> all;
  std::vector<uint64_t> counts;
  LSVDAG_RETURN_IF_ERROR(comm.allGather(bytes, all, counts));
  if (counts.size() != static_cast<size_t>(comm.size()) || counts[0] != all.size())
    return internalError("a rank other than 0 sent bytes to a broadcast");
  if (root) {
    sent += bytes.size() * static_cast<uint64_t>(comm.size() - 1);
  } else {
    bytes.swap(all);
  }
  return Status::ok();
}

}  // namespace lsvdag::detail
