#include "io/staging.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "io/errors.hpp"

namespace tricept::app {

namespace fs = std::filesystem;

namespace {

/// Writes all of `text` to fd; false (errno set) on a failure.
bool write_all(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      if (w == 0) errno = EIO;
      return false;
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  return true;
}

std::string reason(int e) { return e ? std::strerror(e) : "write error"; }

/// fsync of a file or a folder (opened read-only); throws OutputError naming `shown`. A folder
/// whose file system cannot sync folders (EINVAL) is taken as synced.
void sync_path(const std::string& path, const std::string& shown, bool folder) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (folder ? O_DIRECTORY : 0));
  if (fd < 0) throw OutputError("cannot write '" + shown + "': " + reason(errno));
  const bool ok = ::fsync(fd) == 0 || (folder && errno == EINVAL);
  const int e = errno;
  ::close(fd);
  if (!ok) throw OutputError("cannot write '" + shown + "': " + reason(e));
}

/// The folder that holds `file` ("." for a bare name).
std::string folder_of(const fs::path& file) {
  const fs::path dir = file.parent_path();
  return dir.empty() ? std::string(".") : dir.string();
}

}  // namespace

StagingDir::StagingDir(const std::string& destination) : destination_(destination) {
  std::error_code ec;
  fs::create_directories(destination, ec);
  if (ec || !fs::is_directory(destination))
    throw UsageError("cannot create the output folder '" + destination + "': " +
                     (ec ? ec.message() : std::string("not a folder")));
  std::string pattern = (fs::path(destination) / ".tricept-staging-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr)
    throw UsageError("cannot write into the output folder '" + destination + "'");
  staging_ = pattern;
}

StagingDir::~StagingDir() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string StagingDir::path(const std::string& name) {
  names_.push_back(name);
  return (fs::path(staging_) / name).string();
}

void StagingDir::write(const std::string& name, const std::string& text) {
  const std::string p = path(name);
  const std::string shown = (fs::path(destination_) / name).string();
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw OutputError("cannot write '" + shown + "': " + reason(errno));
  const bool ok = write_all(fd, text);
  const int e = errno;
  if (::close(fd) != 0 || !ok) throw OutputError("cannot write '" + shown + "': " + reason(ok ? errno : e));
}

std::vector<std::string> StagingDir::commit() {
  std::vector<std::string> out;
  for (const std::string& name : names_) {
    const fs::path from = fs::path(staging_) / name;
    if (!fs::exists(from)) throw std::runtime_error("missing output file '" + name + "'");
  }
  // Each file's data on disk before any takes its name (also those another process wrote,
  // gnuplot's plots), then the renames, then the folder that holds the new names.
  for (const std::string& name : names_) sync_path((fs::path(staging_) / name).string(), (fs::path(destination_) / name).string(), false);
  for (const std::string& name : names_) {
    const fs::path to = fs::path(destination_) / name;
    std::error_code ec;
    fs::rename(fs::path(staging_) / name, to, ec);
    if (ec) throw OutputError("cannot write '" + to.string() + "': " + ec.message());
    out.push_back(to.string());
  }
  if (!names_.empty()) sync_path(destination_, destination_, true);
  names_.clear();
  return out;
}

namespace {

/// mkstemp, then the mode a plain open() would give (0666 less the umask; mkstemp's is 0600):
/// outputs such as a report are for others to read.
int make_temporary(std::string& tmp) {
  static const mode_t mask = [] {
    const mode_t m = ::umask(0);
    ::umask(m);
    return m;
  }();
  const int fd = ::mkstemp(tmp.data());
  if (fd >= 0) ::fchmod(fd, 0666 & ~mask);
  return fd;
}

/// Where an output named `path` goes. A symbolic link is followed (the file it names is replaced,
/// not the link); a folder is refused; an existing device, FIFO or socket (`/dev/stdout`,
/// `/dev/full`, a named pipe) is written in place, since renaming a file over it would replace
/// the device node itself.
struct OutputTarget {
  fs::path file;
  bool in_place = false;
};

OutputTarget output_target(const std::string& path) {
  OutputTarget t{fs::path(path), false};
  std::error_code ec;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(t.file, ec)); ++hops) {
    const fs::path next = fs::read_symlink(t.file, ec);  // also a link to a file not yet there
    if (ec) break;
    t.file = next.is_absolute() ? next : t.file.parent_path() / next;
  }
  const fs::file_status st = fs::status(t.file, ec);
  if (fs::is_directory(st)) throw UsageError("cannot write '" + path + "': it is a folder");
  t.in_place = fs::exists(st) && !fs::is_regular_file(st);
  return t;
}

/// The folder of a new file, and the hidden temporary beside it (its descriptor in `fd`).
std::string open_temporary(const std::string& path, const fs::path& target, int& fd) {
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError("cannot write '" + path + "': no such folder '" + dir.string() + "'");
  std::string tmp = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  fd = make_temporary(tmp);
  if (fd < 0) throw UsageError("cannot write '" + path + "': the folder is not writable (" + reason(errno) + ")");
  return tmp;
}

}  // namespace

void commit_file(const std::string& from, const std::string& to) {
  sync_path(from, to, false);
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) throw OutputError("cannot write '" + to + "': " + ec.message());
  sync_path(folder_of(fs::path(to)), to, true);
}

void write_file_atomic(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.write(text);
  f.commit();
}

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  const OutputTarget t = output_target(path);
  target_ = t.file.string();
  if (t.in_place) {
    fd_ = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) throw OutputError("cannot write '" + path + "': " + reason(errno));
    return;
  }
  tmp_ = open_temporary(path, t.file, fd_);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

void AtomicFile::write(const std::string& text) {
  if (!write_all(fd_, text)) throw OutputError("cannot write '" + path_ + "': " + reason(errno));
  written_ += static_cast<long long>(text.size());
  // A long stream (path's rows): the kernel starts writing each 8 MB out to the disk as it comes
  // (asynchronously; a hint, its failure ignored), so that commit's fsync waits for the tail only
  // and not for the whole file (104 MB: 41 ms of fsync at the end before).
  constexpr long long kWriteBehind = 8LL << 20;
  if (!tmp_.empty() && written_ - flushed_ >= kWriteBehind) {
    (void)::sync_file_range(fd_, flushed_, written_ - flushed_, SYNC_FILE_RANGE_WRITE);
    flushed_ = written_;
  }
}

void AtomicFile::commit() {
  // A device or pipe is not synced (fsync fails on a pipe); a file is, before it takes the name.
  errno = 0;
  bool ok = tmp_.empty() || ::fsync(fd_) == 0;
  int e = errno;
  if (::close(fd_) != 0 && ok) {
    ok = false;
    e = errno;
  }
  fd_ = -1;
  if (ok && !tmp_.empty()) {
    std::error_code ec;
    fs::rename(tmp_, target_, ec);
    if (ec) throw OutputError("cannot write '" + path_ + "': " + ec.message());
    tmp_.clear();
    sync_path(folder_of(fs::path(target_)), path_, true);  // the new name itself on disk
  }
  if (!ok) throw OutputError("cannot write '" + path_ + "': " + reason(e));
  tmp_.clear();
}

}  // namespace tricept::app
