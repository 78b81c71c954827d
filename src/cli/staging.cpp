#include "staging.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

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

}  // namespace tricept::cli
