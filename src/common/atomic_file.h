// Files that appear complete or not at all: a writer fills a hidden temporary next to the target,
// which is fsynced and renamed over it, then the directory is fsynced. A crash (even SIGKILL) at
// any moment leaves either the old file or the new one under the final name, never a torn one;
// at worst a hidden `.<stem>.part-<pid><ext>` temporary stays behind.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace hrssm {

// The temporary for `path`: same directory, ".<stem>.part-<pid><ext>" (the extension is kept
// because some writers, FFmpeg's muxers, choose the format by it).
std::string temp_path_for(const std::string& path);
// Whether a file name is such a temporary (for tests and cleanup).
bool is_temp_file_name(const std::string& file_name);

// Throws the error for a failed write of `what` with errno `err`: IoError when the system ran out
// of room or failed (ENOSPC, EDQUOT, EFBIG, EIO; 0: unknown), else UsageError (no such folder, no permission:
// the user's path is the problem).
[[noreturn]] void throw_write_error(const std::string& what, int err);
bool is_io_failure(int err);  // the errno values above that make an IoError

// The temporaries inside `dir` (and its sub-folders when `recursive`), as paths; none when `dir`
// does not exist.
std::vector<std::string> find_temp_files(const std::string& dir, bool recursive);
// Deletes the temporaries directly inside `dir` that a killed writer left; returns their paths.
// Only for folders whose writers are known to be gone (a logdir whose lock this process holds).
std::vector<std::string> remove_temp_files(const std::string& dir);

// Makes the finished temporary `temp` the file `path`: fsync, rename, fsync of the directory.
// IoError when a step fails; `temp` is then removed and `path` keeps its old content.
void commit_temp_file(const std::string& temp, const std::string& path);

// Writes `path` atomically through `write` (which fills a stream on the temporary). If `write`
// throws, or the stream fails (disk full), the temporary is removed, `path` is untouched and the
// error propagates (a failed stream as IoError).
void atomic_write(const std::string& path, const std::function<void(std::ostream&)>& write);
void atomic_write_text(const std::string& path, const std::string& content);

// Writes `path` in place through `write` and fsyncs it (no temporary, no rename): for files in
// a folder that nothing names until all of it is written (a replay slot; see
// train/driver_checkpoint.cpp), which then needs one sync_directory. Errors as atomic_write;
// on failure `path` is removed.
void write_synced(const std::string& path, const std::function<void(std::ostream&)>& write);
// fsyncs a directory, making the names created in it durable.
void sync_directory(const std::string& dir);

}  // namespace hrssm
