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
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  errno = 0;
  f << text;
  f.close();
  if (!f) throw OutputError("cannot write '" + (fs::path(destination_) / name).string() + "': " + (errno ? std::strerror(errno) : "write error"));
}

std::vector<std::string> StagingDir::commit() {
  std::vector<std::string> out;
  for (const std::string& name : names_) {
    const fs::path from = fs::path(staging_) / name;
    if (!fs::exists(from)) throw std::runtime_error("missing output file '" + name + "'");
  }
  for (const std::string& name : names_) {
    const fs::path to = fs::path(destination_) / name;
    std::error_code ec;
    fs::rename(fs::path(staging_) / name, to, ec);
    if (ec) throw OutputError("cannot write '" + to.string() + "': " + ec.message());
    out.push_back(to.string());
  }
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
  }
  if (!ok) throw OutputError("cannot write '" + path_ + "': " + reason(e));
  tmp_.clear();
}

}  // namespace tricept::app
