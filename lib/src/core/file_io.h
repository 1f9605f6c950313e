// Whole-file reads, and replacing a file atomically: write a temporary file
// beside the target, flush it, rename it over the target. A failure at any
// step removes the temporary file and leaves the target as it was.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lsvdag/status.h"

namespace lsvdag::detail {

/// Creates a temporary file in the directory of `path`, calls
/// `fill(fd, tempPath)` to write its contents, then fsyncs, closes and
/// renames it to `path`. Errors are kIoError naming `path` and the reason, or
/// whatever `fill` returned.
///
/// An existing `path` is replaced and its permission bits kept; a symbolic
/// link is followed (the file it names is replaced, the link stays; a link to
/// nothing is an error). The temporary file is named
/// ".NAME.tmp-HOST-PID-N": before creating it, such files of processes of
/// this host that no longer run (killed before they could clean up) are
/// removed.
Status replaceFileAtomically(
    const std::string& path,
    const std::function<Status(int fd, const std::string& tempPath)>& fill);

/// "HOST-PID" of this process, HOST the host name with characters other than
/// letters, digits, '.' and '-' replaced by '_': names temporary and spill
/// files so that a later run can tell those a dead process left.
std::string processTag();

/// Removes the files of `dir` named `prefix` + "HOST-PID-" + a suffix without
/// '-', where HOST is this host and no process PID runs. Best effort: errors
/// are ignored. Returns how many were removed.
size_t removeStaleFiles(const std::string& dir, const std::string& prefix);

/// Writes all of `data` to `fd`, retrying short writes; kIoError naming `path`.
Status writeAllBytes(int fd, const uint8_t* data, size_t size, const std::string& path);

/// The same at file offset `offset` (pwrite; the file position is unchanged).
Status writeAllBytesAt(int fd, const uint8_t* data, size_t size, uint64_t offset,
                       const std::string& path);

/// The whole file at `path`. kIoError naming the path when it is missing, a
/// directory, or cannot be read; `what` names the expected kind of file in
/// the directory message ("mesh file", "file").
Result<std::vector<uint8_t>> readWholeFile(const std::string& path, const char* what = "file");

/// Opens `path` read-only (O_CLOEXEC) and sets `*size` to its length. Returns
/// the descriptor, or kIoError naming the path when it cannot be opened or
/// stat'ed, is a directory or is not a regular file.
Result<int> openRegularFile(const std::string& path, uint64_t* size);

/// The text of an errno value.
std::string systemErrorText(int err);

}  // namespace lsvdag::detail
