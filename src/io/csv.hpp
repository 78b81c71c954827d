#pragma once
/// \file
/// The one reader of text files a line at a time, and the one CSV field splitter, under every
/// CSV and G-code reader of the tool (the measurements and maps tables, `path`'s streamed
/// toolpaths, the design checkpoint): a block at a time (constant memory whatever the file),
/// LF or CRLF line ends, a UTF-8 byte-order mark on the first line dropped, a NUL byte refused
/// (not a text file), a line longer than the limit refused, optionally a total size limit.
/// Errors are UsageError (exit 2): "PREFIX NAME:LINE[:COLUMN]: why".

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace tricept::app {

class LineReader {
 public:
  /// Reads `file` (not owned). `name` names it in messages, after `prefix` (e.g. "path: ");
  /// lines longer than `max_line` bytes are refused; `max_bytes` > 0 refuses a longer input
  /// ("NAME: larger than ...") once it is passed, so an endless stream ends too.
  LineReader(std::FILE* file, std::string name, std::size_t max_line, std::string prefix = "", std::size_t max_bytes = 0);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// The next line without its end: a view into the buffer, valid until the next call. False
  /// at the end of the input.
  bool next(std::string_view& line);
  /// The number of the line `next` gave last (1-based).
  long line() const { return line_; }
  const std::string& name() const { return name_; }
  /// Throws "PREFIX NAME:LINE[:COLUMN]: why".
  [[noreturn]] void fail(const std::string& why, long column = 0) const;

 private:
  std::FILE* file_;
  std::string name_, prefix_;
  std::size_t max_line_, max_bytes_, total_ = 0;
  long line_ = 0;
  // Bytes [begin_, end_) of the block not yet split into lines. Not zero-filled (fread writes
  // what is read): a 1 MiB memset per reader was most of the time on short inputs.
  std::unique_ptr<char[]> block_;
  std::size_t capacity_ = 0, begin_ = 0, end_ = 0;
  bool eof_ = false;
};

/// Splits a CSV line at its commas (no quoting) into views of it, as written (padding kept),
/// and each field's first column (1-based) into `columns` when given. Vectors reused.
void split_csv(std::string_view line, std::vector<std::string_view>& fields, std::vector<long>* columns = nullptr);

/// A field without its padding (spaces and tabs at either end).
std::string_view trim_field(std::string_view s);

}  // namespace tricept::app
