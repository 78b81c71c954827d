#include "staging.hpp"

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

#include "errors.hpp"

namespace tricept::cli {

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
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write '" + p + "'");
}

std::vector<std::string> StagingDir::commit() {
  std::vector<std::string> out;
  for (const std::string& name : names_) {
    const fs::path from = fs::path(staging_) / name;
    if (!fs::exists(from)) throw std::runtime_error("missing output file '" + name + "'");
  }
  for (const std::string& name : names_) {
    const fs::path to = fs::path(destination_) / name;
    fs::rename(fs::path(staging_) / name, to);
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

}  // namespace

void write_file_atomic(const std::string& path, const std::string& text) {
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError("cannot write '" + path + "': no such folder '" + dir.string() + "'");
  std::string tmp = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = make_temporary(tmp);
  if (fd < 0) throw UsageError("cannot write '" + path + "': the folder is not writable");
  const char* p = text.data();
  std::size_t left = text.size();
  bool ok = true;
  while (left > 0 && ok) {
    const ssize_t w = ::write(fd, p, left);
    if (w <= 0) ok = false;
    else {
      p += w;
      left -= static_cast<std::size_t>(w);
    }
  }
  ok = ::fsync(fd) == 0 && ok;
  ok = ::close(fd) == 0 && ok;
  if (ok) {
    fs::rename(tmp, target, ec);
    ok = !ec;
  }
  if (!ok) {
    fs::remove(tmp, ec);
    throw UsageError("cannot write '" + path + "' (disk full or not writable)");
  }
}

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError("cannot write '" + path + "': no such folder '" + dir.string() + "'");
  tmp_ = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  fd_ = make_temporary(tmp_);
  if (fd_ < 0) throw UsageError("cannot write '" + path + "': the folder is not writable");
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

void AtomicFile::write(const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t w = ::write(fd_, p, left);
    if (w <= 0) throw UsageError("cannot write '" + path_ + "' (disk full or not writable)");
    p += w;
    left -= static_cast<std::size_t>(w);
  }
}

void AtomicFile::commit() {
  bool ok = ::fsync(fd_) == 0;
  ok = ::close(fd_) == 0 && ok;
  fd_ = -1;
  std::error_code ec;
  if (ok) {
    fs::rename(tmp_, path_, ec);
    ok = !ec;
  }
  if (!ok) throw UsageError("cannot write '" + path_ + "' (disk full or not writable)");
  tmp_.clear();
}

}  // namespace tricept::cli
