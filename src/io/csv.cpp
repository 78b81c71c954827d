// The line reader and the CSV splitter (csv.hpp).
#include "io/csv.hpp"

#include <algorithm>
#include <cstring>

#include "io/errors.hpp"

namespace tricept::app {

LineReader::LineReader(std::FILE* file, std::string name, std::size_t max_line, std::string prefix, std::size_t max_bytes)
    : file_(file), name_(std::move(name)), prefix_(std::move(prefix)), max_line_(max_line), max_bytes_(max_bytes) {}

LineReader::~LineReader() = default;

void LineReader::fail(const std::string& why, long column) const {
  throw UsageError(prefix_ + name_ + ":" + std::to_string(line_) + (column > 0 ? ":" + std::to_string(column) : "") + ": " + why);
}

bool LineReader::next(std::string_view& line) {
  constexpr std::size_t kBlock = 1 << 20;
  while (true) {
    const char* start = block_.get() + begin_;
    const void* nl = end_ > begin_ ? std::memchr(start, '\n', end_ - begin_) : nullptr;  // (no null pointer to memchr)
    if (nl != nullptr || (eof_ && end_ > begin_)) {
      const std::size_t n = nl != nullptr ? static_cast<std::size_t>(static_cast<const char*>(nl) - start) : end_ - begin_;
      ++line_;
      if (n > max_line_) fail("line longer than " + std::to_string(max_line_) + " bytes");
      line = std::string_view(start, n);
      begin_ += nl != nullptr ? n + 1 : n;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line_ == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.remove_prefix(3);  // UTF-8 BOM
      if (!line.empty() && std::memchr(line.data(), '\0', line.size()) != nullptr) fail("a NUL byte (not a text file)");
      return true;
    }
    if (eof_) return false;
    if (end_ - begin_ > max_line_) {
      ++line_;
      fail("line longer than " + std::to_string(max_line_) + " bytes");
    }
    // Keep the partial line, then read the next block after it.
    if (end_ > begin_) std::memmove(block_.get(), block_.get() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
    if (capacity_ < end_ + kBlock) {
      auto grown = std::make_unique_for_overwrite<char[]>(end_ + kBlock);
      if (end_ > 0) std::memcpy(grown.get(), block_.get(), end_);
      block_ = std::move(grown);
      capacity_ = end_ + kBlock;
    }
    const std::size_t got = std::fread(block_.get() + end_, 1, kBlock, file_);
    end_ += got;
    total_ += got;
    if (max_bytes_ > 0 && total_ > max_bytes_)
      throw UsageError(prefix_ + name_ + ": larger than " +
                       (max_bytes_ % (std::size_t(1) << 30) == 0 ? std::to_string(max_bytes_ >> 30) + " GiB"
                                                                 : std::to_string(max_bytes_) + " bytes"));
    if (got < kBlock) {
      if (std::ferror(file_)) throw UsageError(prefix_ + name_ + ": read error after line " + std::to_string(line_));
      eof_ = true;
    }
  }
}

void split_csv(std::string_view line, std::vector<std::string_view>& fields, std::vector<long>* columns) {
  // The fields counted first, then written by index into vectors that keep their capacity from
  // line to line: no capacity check and no reload of the vector's end for each field (a push_back
  // a field was a third of path's reader under Clang, which reloaded the end after every store).
  const std::size_t n = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  fields.resize(n);
  std::string_view* f = fields.data();
  long* col = nullptr;
  if (columns) {
    columns->resize(n);
    col = columns->data();
  }
  std::size_t start = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t c = k + 1 < n ? line.find(',', start) : line.size();
    f[k] = std::string_view(line.data() + start, c - start);
    if (col) col[k] = static_cast<long>(start) + 1;
    start = c + 1;
  }
}

std::string_view trim_field(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace tricept::app
