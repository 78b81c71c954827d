#pragma once
/// \file
/// Atomic output of a set of files: everything is written into a hidden staging folder inside
/// the destination, then each file is synced and renamed into place (rename is atomic on one
/// file system), and the destination folder synced. Until `commit`, the destination holds no new
/// or partial file; the staging folder is removed whatever happens.

#include <string>
#include <vector>

namespace tricept::app {

class StagingDir {
 public:
  /// Creates `destination` (and parents) if needed, then the staging folder in it. Throws
  /// UsageError when the destination cannot be created or written.
  explicit StagingDir(const std::string& destination);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  /// The staging path of a file named `name`; the file is committed when it exists by then.
  std::string path(const std::string& name);
  /// Writes `text` to the staged file `name`; throws OutputError on failure (disk full).
  void write(const std::string& name, const std::string& text);
  /// The staging folder (e.g. the working folder of a plotting process).
  const std::string& folder() const { return staging_; }
  /// Renames every staged file into the destination; returns the final paths.
  std::vector<std::string> commit();

 private:
  std::string destination_, staging_;
  std::vector<std::string> names_;
};

/// Puts the finished file `from` in place as `to` durably: fsync of the file, rename (atomic on
/// one file system), fsync of the folder, so that after a power loss `to` is the old file or the
/// whole new one, never an empty one. Throws OutputError on failure (`from` is then the caller's
/// to remove).
void commit_file(const std::string& from, const std::string& to);

/// Writes one file atomically: into a hidden temporary file beside it, then synced and renamed
/// over `path`, and its folder synced
/// (a symbolic link's file; an existing device or FIFO such as /dev/stdout is written in place).
/// On any failure no file (and no temporary) is left: UsageError when the folder is missing or
/// not writable, OutputError (exit 5) when the writing fails (disk full).
void write_file_atomic(const std::string& path, const std::string& text);

/// A file written as a stream and put in place atomically: the text goes into a hidden
/// temporary file beside `path`, renamed over it by `commit`; until then (and on any failure,
/// exception or signal) `path` is untouched and the temporary is removed by the destructor.
class AtomicFile {
 public:
  /// Throws UsageError when the folder does not exist or is not writable, or `path` is a folder.
  /// An existing device or FIFO is written in place; a symbolic link's file is replaced.
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Appends `text`; throws OutputError on a write error (disk full).
  void write(const std::string& text);
  /// Flushes, syncs and renames into place; throws OutputError on failure.
  void commit();

 private:
  std::string path_, target_, tmp_;
  int fd_ = -1;
  long long written_ = 0, flushed_ = 0;  ///< bytes written, and handed to the disk's write-back
};

}  // namespace tricept::app
