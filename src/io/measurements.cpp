#include "io/measurements.hpp"

#include <cerrno>
#include <cstdio>
#include <memory>

#include "io/csv.hpp"

#include <algorithm>
#include <charconv>
#include <iterator>
#include <cmath>
#include <cstring>
#include <limits>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "io/errors.hpp"
#include "io/text.hpp"
#include "io/output.hpp"

namespace tricept::app {
namespace {

/// The fields of a line, padding stripped, into `out` (reused from line to line).
void split(std::string_view line, std::vector<std::string_view>& out) {
  split_csv(line, out);
  for (std::string_view& f : out) f = trim_field(f);
}

constexpr double kMaxCsvMagnitude = 1e9;

/// Reads a CSV a line at a time into a table: the header, then the records.
class CsvParser {
 public:
  CsvParser(const std::string& source, const std::vector<std::string>& text_columns) : text_columns_(text_columns) {
    table_.source = source;
  }

  /// One line, its end, byte-order mark, NUL and length checked by the LineReader.
  void line(std::string_view l, int number) {
    line_ = number;
    const std::string& source = table_.source;
    const std::string_view trimmed = trim_field(l);
    if (trimmed.empty() || trimmed[0] == '#') return;
    split(l, fields_);
    if (table_.header.empty()) {
      for (std::size_t c = 0; c < fields_.size(); ++c) {
        if (fields_[c].empty())
          throw UsageError(source + ":" + std::to_string(line_) + ": header: column " + std::to_string(c + 1) + " has no name");
        for (std::size_t d = 0; d < c; ++d)
          if (fields_[d] == fields_[c])
            throw UsageError(source + ":" + std::to_string(line_) + ": header: column '" + std::string(fields_[c]) + "' given twice");
      }
      table_.set_header(std::vector<std::string>(fields_.begin(), fields_.end()), text_columns_);
      return;
    }
    if (fields_.size() != table_.header.size())
      throw UsageError(source + ":" + std::to_string(line_) + ": " + std::to_string(fields_.size()) + " fields, the header has " +
                       std::to_string(table_.header.size()));
    table_.add_record(fields_, line_);
  }

  CsvTable finish() {
    if (table_.header.empty()) throw UsageError(table_.source + ": empty: no header row");
    if (table_.size() == 0) throw UsageError(table_.source + ": no records after the header row");
    return std::move(table_);
  }

 private:
  CsvTable table_;
  const std::vector<std::string>& text_columns_;
  std::vector<std::string_view> fields_;
  int line_ = 0;
};

}  // namespace

void CsvTable::set_header(std::vector<std::string> names, const std::vector<std::string>& text_columns) {
  header = std::move(names);
  text_index_.assign(header.size(), -1);
  text_columns_ = 0;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string n = lower_case(header[c]);
    const bool listed = std::find(text_columns.begin(), text_columns.end(), header[c]) != text_columns.end();
    if (n == "id" || n == "point" || n == "name" || listed) text_index_[c] = text_columns_++;
  }
}

void CsvTable::add_field(std::string_view text, std::size_t column) {
  if (text_index_[column] >= 0) texts_.emplace_back(text);
  double v = 0.0;
  if (read_number(text, v) == NumberStatus::ok && std::abs(v) <= kMaxCsvMagnitude) {
    values_.push_back(v);
  } else {
    others_.emplace_back(values_.size(), std::string(text));
    values_.push_back(std::numeric_limits<double>::quiet_NaN());
  }
}

void CsvTable::add_record(const std::vector<std::string_view>& fields, int line) {
  for (std::size_t c = 0; c < fields.size(); ++c) add_field(fields[c], c);
  lines.push_back(line);
}

void CsvTable::add_numbers(const double* values, int line) {
  for (std::size_t c = 0; c < header.size(); ++c) {
    const double v = values[c];
    if (!(std::abs(v) <= 1e9)) {
      others_.emplace_back(values_.size(), std::isnan(v) ? std::string("nan") : std::isinf(v) ? std::string(v > 0 ? "inf" : "-inf")
                                                                                                   : exact_number(v));
      values_.push_back(std::numeric_limits<double>::quiet_NaN());
    } else {
      values_.push_back(v);
    }
  }
  lines.push_back(line);
}

void CsvTable::add_record_from(const std::vector<std::pair<const CsvTable*, std::pair<std::size_t, int>>>& fields, int line) {
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const CsvTable& t = *fields[k].first;
    const auto [r, c] = fields[k].second;
    const std::size_t cell = r * t.header.size() + static_cast<std::size_t>(c);
    if (text_index_[k] >= 0) texts_.push_back(t.is_text_column(c) ? t.text(r, c) : std::string());
    if (const std::string* other = t.other_text(cell)) others_.emplace_back(values_.size(), *other);
    values_.push_back(t.values_[cell]);
  }
  lines.push_back(line);
}

const std::string* CsvTable::other_text(std::size_t cell) const {
  const auto it = std::lower_bound(others_.begin(), others_.end(), cell, [](const auto& o, std::size_t k) { return o.first < k; });
  return it != others_.end() && it->first == cell ? &it->second : nullptr;
}

int CsvTable::column(std::string_view name) const {
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c] == name) return static_cast<int>(c);
  return -1;
}

int CsvTable::require(std::string_view name) const {
  const int c = column(name);
  if (c < 0) throw UsageError(source + ": missing column '" + std::string(name) + "' in the header row");
  return c;
}

double CsvTable::number(std::size_t r, int c) const {
  const std::size_t cell = r * header.size() + static_cast<std::size_t>(c);
  const std::string* s = other_text(cell);
  if (s == nullptr) return values_[cell];
  const std::string where = source + ":" + std::to_string(lines[r]) + ": column " + header[static_cast<std::size_t>(c)];
  double v = 0.0;
  const NumberStatus st = read_number(*s, v);
  if (st == NumberStatus::empty) throw UsageError(where + ": empty, expected a number");
  if (st == NumberStatus::ok)  // read, but beyond the bound
    throw UsageError(where + ": out of range: |value| must be at most 1e9, got " + *s);
  throw UsageError(where + ": " + number_problem(st) + ": \"" + *s + "\"");
}

const std::string& CsvTable::text(std::size_t r, int c) const {
  return texts_[r * static_cast<std::size_t>(text_columns_) + static_cast<std::size_t>(text_index_[static_cast<std::size_t>(c)])];
}

namespace {

/// The table of a CSV read from `file` by the one line reader.
CsvTable read_csv_stream(std::FILE* file, const std::string& source, const std::vector<std::string>& text_columns) {
  CsvParser parser(source, text_columns);
  // Refused one byte past the limit: a 10 GB file or an endless stream (stdin, /dev/zero) after 1 GiB.
  LineReader reader(file, source, kMaxCsvLine, "", kMaxCsvBytes);
  std::string_view line;
  while (reader.next(line)) parser.line(line, static_cast<int>(reader.line()));
  return parser.finish();
}

}  // namespace

CsvTable parse_csv(std::string_view text, const std::string& source, const std::vector<std::string>& text_columns) {
  if (text.empty()) return CsvParser(source, text_columns).finish();  // (fmemopen wants a size)
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(fmemopen(const_cast<char*>(text.data()), text.size(), "r"), std::fclose);
  if (!file) throw UsageError(source + ": cannot read the text: " + std::strerror(errno));
  return read_csv_stream(file.get(), source, text_columns);
}

CsvTable read_csv_file(const std::string& path, const std::vector<std::string>& text_columns) {
  if (path == "-") return read_csv_stream(stdin, "<stdin>", text_columns);
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!file) throw UsageError(path + ": cannot open the file");
  return read_csv_stream(file.get(), path, text_columns);
}

std::optional<TrackerModel> tracker_from_options(const TrackerOptions& o, const std::string& command) {
  if (!o.station) {
    if (o.range || o.transverse)
      throw UsageError(command + ": --tracker-range and --tracker-transverse need --tracker X,Y,Z (the station)");
    return std::nullopt;
  }
  const auto pair = [&](const std::optional<Eigen::Vector2d>& v, const char* option, const char* a, const char* b) {
    if (!v) throw UsageError(command + ": --tracker needs " + option + " " + a + "," + b + " [um, um/m]");
    const Eigen::Vector2d x = *v;
    if (!(x[0] > 0.0) || !(x[1] >= 0.0) || !(x[0] <= 1e6) || !(x[1] <= 1e6))
      throw UsageError(command + ": " + option + ": " + a + " must be positive and " + b + " not negative (at most 1e6), got '" +
                       exact_number(x[0]) + "," + exact_number(x[1]) + "'");
    return x;
  };
  if (!o.station->allFinite()) throw UsageError(command + ": --tracker: the station X,Y,Z is not finite");
  TrackerModel m;
  m.station = *o.station;
  const Eigen::Vector2d r = pair(o.range, "--tracker-range", "A", "B");
  const Eigen::Vector2d tr = pair(o.transverse, "--tracker-transverse", "C", "D");
  m.range_um = r[0];
  m.range_um_per_m = r[1];
  m.transverse_um = tr[0];
  m.transverse_um_per_m = tr[1];
  m.coverage_factor = o.k;
  return m;
}

std::vector<ToolPointMeasurement> measurements_from_csv(const CsvTable& t, const std::optional<InstrumentModel>& instrument,
                                                        const std::optional<TrackerModel>& tracker, double unit_mm) {
  const int a0 = t.require("A0"), a1 = t.require("A1"), am1 = t.require("A-1");
  const int x = t.require("x"), y = t.require("y"), z = t.require("z");
  const int sx = t.column("sx"), sy = t.column("sy"), sz = t.column("sz"), sigma = t.column("sigma"), id = t.column("id");
  const std::vector<std::pair<std::string, int>> temps = temperature_columns(t);
  static const char* const kCov[6] = {"sxx", "sxy", "sxz", "syy", "syz", "szz"};
  int cov[6];
  int cov_given = 0;
  for (int k = 0; k < 6; ++k) cov_given += (cov[k] = t.column(kCov[k])) >= 0 ? 1 : 0;
  const bool full = cov_given > 0;
  if (full && cov_given < 6) throw UsageError(t.source + ": give all of the columns sxx, sxy, sxz, syy, syz, szz, or none");
  const bool per_axis = sx >= 0 || sy >= 0 || sz >= 0;
  if (per_axis && (sx < 0 || sy < 0 || sz < 0)) throw UsageError(t.source + ": give all of the columns sx, sy, sz, or none");
  if (per_axis && sigma >= 0) throw UsageError(t.source + ": give the columns sx, sy, sz or the column sigma, not both");
  if (full && (per_axis || sigma >= 0))
    throw UsageError(t.source + ": give the covariance columns sxx..szz or the columns sx, sy, sz or sigma, not both");
  const bool in_file = full || per_axis || sigma >= 0;
  if (in_file && tracker)
    throw UsageError(t.source + ": the file gives the uncertainty of its points; --tracker is for a file without (drop one)");
  if (instrument && tracker) throw UsageError(t.source + ": give --instrument or --tracker, not both");
  if (!in_file && !instrument && !tracker)
    throw UsageError(t.source + ": no standard uncertainty: give the columns sxx..szz, sx, sy, sz or sigma [mm], or --instrument A,B, or --tracker");
  // Every field a number first (a pass over the table's numbers): a bad last line of a 100 MB
  // file fails before 2.6 million measurements are built (1.0 GB resident, against the table's
  // 0.15 GB; issue 51).
  std::vector<int> numeric = {a0, a1, am1, x, y, z};
  if (full) numeric.insert(numeric.end(), cov, cov + 6);
  if (per_axis) numeric.insert(numeric.end(), {sx, sy, sz});
  if (sigma >= 0) numeric.push_back(sigma);
  for (const auto& [name, temp] : temps) numeric.push_back(temp);
  for (std::size_t r = 0; r < t.size(); ++r)
    for (int c : numeric) (void)t.number(r, c);
  std::vector<ToolPointMeasurement> out;
  out.reserve(t.size());
  for (std::size_t r = 0; r < t.size(); ++r) {
    ToolPointMeasurement m;
    m.commanded = Eigen::Vector3d(t.number(r, a0), t.number(r, a1), t.number(r, am1));
    m.point = unit_mm * Eigen::Vector3d(t.number(r, x), t.number(r, y), t.number(r, z));
    const std::string where = t.source + ":" + std::to_string(t.lines[r]);
    for (int k = 0; k < 3; ++k)
      if (!(m.commanded[k] > 0.0))
        throw UsageError(where + ": column " + t.header[static_cast<std::size_t>(k == 0 ? a0 : k == 1 ? a1 : am1)] +
                         ": a commanded rod length must be positive");
    if (full || tracker) {
      if (full) {
        double v[6];
        for (int k = 0; k < 6; ++k) v[k] = t.number(r, cov[k]);
        m.covariance << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
        m.covariance *= unit_mm * unit_mm;
      } else if (!tracker->covariance_at(m.point, m.covariance)) {
        throw UsageError(where + ": the tracker model gives no covariance here (the point at the station)");
      }
      m.has_covariance = true;
      Eigen::Matrix3d W;
      if (!whitening_of(m, W))
        throw UsageError(where + ": columns sxx..szz: the covariance is not positive definite");
      m.sigma = m.covariance.diagonal().cwiseSqrt();
    } else if (per_axis) {
      m.sigma = unit_mm * Eigen::Vector3d(t.number(r, sx), t.number(r, sy), t.number(r, sz));
    } else if (sigma >= 0) {
      m.sigma = Eigen::Vector3d::Constant(unit_mm * t.number(r, sigma));
    } else {
      m.sigma = Eigen::Vector3d::Constant(1e-3 * (instrument->a_um + instrument->b_um_per_m * 1e-3 * m.point.norm()));
    }
    for (int k = 0; k < 3; ++k)
      if (!(m.sigma[k] > 0.0))
        throw UsageError(where + ": column " + (per_axis ? t.header[static_cast<std::size_t>(k == 0 ? sx : k == 1 ? sy : sz)] : std::string(sigma >= 0 ? "sigma" : "(instrument model)")) +
                         ": a standard uncertainty must be positive");
    for (std::size_t j = 0; j < temps.size(); ++j) {
      const int temp = temps[j].second;
      const double T = m.temperature_deviation_K[j] = t.number(r, temp);
      if (T < -273.15 || T > 1000.0)
        throw UsageError(where + ": column " + t.header[static_cast<std::size_t>(temp)] + ": a temperature in degC within [-273.15, 1000], got " +
                         format("%.17g", T));
    }
    m.id = id >= 0 ? t.text(r, id) : std::to_string(t.lines[r]);
    m.line = t.lines[r];
    out.push_back(m);
  }
  return out;
}

int temperature_column(const CsvTable& t) {
  const std::vector<std::pair<std::string, int>> c = temperature_columns(t);
  return c.empty() ? -1 : c.front().second;
}

std::vector<std::pair<std::string, int>> temperature_columns(const CsvTable& t) {
  std::vector<std::pair<std::string, int>> out;
  const int single = t.column("T") >= 0 ? t.column("T") : t.column("t");
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    const std::string& h = t.header[c];
    if (h.size() > 2 && (h[0] == 'T' || h[0] == 't') && h[1] == '_') out.emplace_back(h.substr(2), static_cast<int>(c));
  }
  if (single >= 0 && !out.empty())
    throw UsageError(t.source + ": columns " + t.header[static_cast<std::size_t>(single)] + " and " +
                     t.header[static_cast<std::size_t>(out.front().second)] +
                     ": give one temperature a line (T) or one an element (T_NAME for the config's thermal.NAME), not both");
  if (out.size() > static_cast<std::size_t>(kMaxThermalTerms))
    throw UsageError(format("%s: %zu temperature columns T_NAME: at most %d (one an element: rods, base, platform, tool)", t.source.c_str(),
                            out.size(), kMaxThermalTerms));
  for (std::size_t a = 0; a < out.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (out[a].first == out[b].first) throw UsageError(t.source + ": column T_" + out[a].first + " twice");
  if (single >= 0) out.emplace_back("", single);
  return out;
}

double length_unit_mm(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::m: return 1000.0;
    case LengthUnit::in: return 25.4;
    case LengthUnit::um: return 1e-3;
    case LengthUnit::mm: break;
  }
  return 1.0;
}

namespace {

/// The id column of a table (id, point or name, in any case), or UsageError.
int id_column(const CsvTable& t, const char* what) {
  for (const char* name : {"id", "point", "name"})
    for (std::size_t c = 0; c < t.header.size(); ++c)
      if (lower_case(t.header[c]) == name) return static_cast<int>(c);
  throw UsageError(t.source + ": no id column (id, Point or Name) to join the " + what + " on");
}

/// id -> row, refusing an id given twice or an empty one.
std::vector<std::pair<std::string, std::size_t>> ids_of(const CsvTable& t, int c) {
  std::vector<std::pair<std::string, std::size_t>> out;
  for (std::size_t r = 0; r < t.size(); ++r) {
    const std::string& id = t.text(r, c);
    if (id.empty()) throw UsageError(t.source + ":" + std::to_string(t.lines[r]) + ": column " + t.header[static_cast<std::size_t>(c)] + ": an empty id");
    out.emplace_back(id, r);
  }
  std::vector<std::pair<std::string, std::size_t>> sorted = out;
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 1; i < sorted.size(); ++i)
    if (sorted[i].first == sorted[i - 1].first)
      throw UsageError(t.source + ":" + std::to_string(t.lines[sorted[i].second]) + ": id '" + sorted[i].first +
                       "' given twice (first on line " + std::to_string(t.lines[sorted[i - 1].second]) + ")");
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<ToolPointMeasurement> measurements_from_files(const CsvTable& poses, const CsvTable& points,
                                                          const std::optional<InstrumentModel>& instrument,
                                                          const std::optional<TrackerModel>& tracker, double unit_mm) {
  const int pid = id_column(poses, "poses"), qid = id_column(points, "points");
  const int a0 = poses.require("A0"), a1 = poses.require("A1"), am1 = poses.require("A-1");
  const auto pose_ids = ids_of(poses, pid), point_ids = ids_of(points, qid);
  // Ids in one file only: the first few of each, by name.
  const auto only_in = [](const std::vector<std::pair<std::string, std::size_t>>& a,
                          const std::vector<std::pair<std::string, std::size_t>>& b, const CsvTable& t) {
    std::vector<std::pair<std::string, std::size_t>> d;
    std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(d),
                        [](const auto& x, const auto& y) { return x.first < y.first; });
    std::sort(d.begin(), d.end(), [](const auto& x, const auto& y) { return x.second < y.second; });  // file order
    std::vector<std::string> names;
    for (const auto& x : d) names.push_back(x.first + " (line " + std::to_string(t.lines[x.second]) + ")");
    return names;
  };
  const std::vector<std::string> only_poses = only_in(pose_ids, point_ids, poses), only_points = only_in(point_ids, pose_ids, points);
  if (!only_poses.empty() || !only_points.empty()) {
    const auto list = [](const std::vector<std::string>& v) {
      std::string s;
      for (std::size_t i = 0; i < std::min<std::size_t>(v.size(), 5); ++i) s += (i ? ", " : "") + v[i];
      if (v.size() > 5) s += format(" and %zu more", v.size() - 5);
      return s;
    };
    std::string msg = poses.source + " and " + points.source + ": the ids do not match:";
    if (!only_poses.empty()) msg += format(" %zu only in the poses (%s)", only_poses.size(), list(only_poses).c_str());
    if (!only_poses.empty() && !only_points.empty()) msg += ";";
    if (!only_points.empty()) msg += format(" %zu only in the points (%s)", only_points.size(), list(only_points).c_str());
    throw UsageError(msg);
  }
  // The points file as a measurement table: its columns by lower-case name, the id first, and
  // the commanded lengths of the pose with the same id after them.
  CsvTable joined;
  joined.source = points.source;
  std::vector<std::string> header{"id"};
  std::vector<int> point_columns{qid};
  for (std::size_t c = 0; c < points.header.size(); ++c)
    if (static_cast<int>(c) != qid) {
      header.push_back(lower_case(points.header[c]));
      point_columns.push_back(static_cast<int>(c));
    }
  for (const char* a : {"A0", "A1", "A-1"}) {
    if (points.column(a) >= 0) throw UsageError(points.source + ": column " + a + " belongs in the poses file");
    header.push_back(a);
  }
  for (std::size_t c = 1; c < header.size(); ++c)
    for (std::size_t d = 0; d < c; ++d)
      if (header[c] == header[d])
        throw UsageError(points.source + ": header: column '" + header[c] + "' given twice (names are read in any case)");
  joined.set_header(std::move(header));
  std::vector<std::size_t> point_row(poses.size());
  for (std::size_t i = 0; i < pose_ids.size(); ++i) point_row[pose_ids[i].second] = point_ids[i].second;
  std::vector<std::pair<const CsvTable*, std::pair<std::size_t, int>>> fields;
  for (std::size_t r = 0; r < poses.size(); ++r) {
    for (int c : {a0, a1, am1})  // a bad number named by the poses file's line
      if (!(poses.number(r, c) > 0.0))
        throw UsageError(poses.source + ":" + std::to_string(poses.lines[r]) + ": column " + poses.header[static_cast<std::size_t>(c)] +
                         ": a commanded rod length must be positive");
    const std::size_t q = point_row[r];
    fields.clear();
    for (int c : point_columns) fields.push_back({&points, {q, c}});
    for (int c : {a0, a1, am1}) fields.push_back({&poses, {r, c}});
    joined.add_record_from(fields, points.lines[q]);
  }
  std::vector<ToolPointMeasurement> out = measurements_from_csv(joined, instrument, tracker, unit_mm);
  for (std::size_t r = 0; r < out.size(); ++r) out[r].id = poses.text(r, pid);
  return out;
}

std::vector<Eigen::Vector3d> commanded_from_csv(const CsvTable& t) {
  const int a0 = t.require("A0"), a1 = t.require("A1"), am1 = t.require("A-1");
  std::vector<Eigen::Vector3d> out;
  for (std::size_t r = 0; r < t.size(); ++r) {
    const Eigen::Vector3d c(t.number(r, a0), t.number(r, a1), t.number(r, am1));
    if (!(c.minCoeff() > 0.0))
      throw UsageError(t.source + ":" + std::to_string(t.lines[r]) + ": a commanded rod length must be positive");
    out.push_back(c);
  }
  return out;
}

}  // namespace tricept::app
