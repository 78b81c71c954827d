#pragma once
/// \file
/// Atomic output of a set of files: everything is written into a hidden staging folder inside
/// the destination, then each file is renamed into place (rename is atomic on one file system).
/// Until `commit`, the destination holds no new or partial file; the staging folder is removed
/// whatever happens.

#include <string>
#include <vector>

namespace tricept::cli {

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
  /// Writes `text` to the staged file `name`; throws std::runtime_error on failure.
  void write(const std::string& name, const std::string& text);
  /// The staging folder (e.g. the working folder of a plotting process).
  const std::string& folder() const { return staging_; }
  /// Renames every staged file into the destination; returns the final paths.
  std::vector<std::string> commit();

 private:
  std::string destination_, staging_;
  std::vector<std::string> names_;
};

/// Writes one file atomically: into a hidden temporary file beside it, then renamed over `path`.
/// On any failure no file (and no temporary) is left and UsageError says why.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace tricept::cli
