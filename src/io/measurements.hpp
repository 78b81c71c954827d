#pragma once
/// \file
/// CSV files of the calibration (docs/calibration.md, "Measurement file"): a header row naming
/// the columns (any order), one record a line, `#` lines comments, CRLF accepted. Every error is
/// one line naming the file, the line and the column (UsageError: exit 2).

#include <array>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tricept/calibration/measurement.hpp"

namespace tricept::app {

/// Longest line and largest file a CSV may have.
inline constexpr std::size_t kMaxCsvLine = 1 << 16;
inline constexpr std::size_t kMaxCsvBytes = std::size_t(1) << 30;

/// A CSV read whole: its header and the records with their line numbers, each field stored as
/// the number it reads as (text_io's read_number, |value| <= 1e9) while the file is read, so
/// that a table takes 8 bytes a field and 4 a record (a 100 MB file of short rows: about 1.3
/// times its size), not a string a field. A field that is not such a number keeps its text, for
/// the error that `number` gives if it is asked for; the fields of an id column (`id`, `point`
/// or `name`, in any case) keep their text too.
struct CsvTable {
  std::string source;
  std::vector<std::string> header;
  std::vector<int> lines;  ///< each record's line in the file

  /// The number of records.
  std::size_t size() const { return lines.size(); }
  /// The index of a column, or -1.
  int column(std::string_view name) const;
  /// A required column's index; throws UsageError naming the file when it is missing.
  int require(std::string_view name) const;
  /// The number in row r, column c; throws UsageError "FILE:LINE: column NAME: ..." when it is not one.
  double number(std::size_t r, int c) const;
  /// The text of row r in a column that keeps it (`is_text_column(c)`).
  const std::string& text(std::size_t r, int c) const;
  /// Whether column c keeps its fields' text: its name is id, point or name in any case.
  bool is_text_column(int c) const { return text_index_[static_cast<std::size_t>(c)] >= 0; }

  /// Sets the header (the parser's, or a join's) and which columns keep text: id, point and
  /// name in any case, and those in `text_columns`.
  void set_header(std::vector<std::string> names, const std::vector<std::string>& text_columns = {});
  /// Appends a record read from `line` (one field per column, padding already stripped).
  void add_record(const std::vector<std::string_view>& fields, int line);
  /// Appends a record of numbers (one per column, no text column): a table built from arrays
  /// (Python's) rather than read. A value that is not finite, or beyond 1e9 in magnitude, is
  /// kept as its text, so that `number` refuses it as it refuses a file's field.
  void add_numbers(const double* values, int line);
  /// Appends a record of fields copied from other tables: field k is column `from[k].second`
  /// of row `from[k].first`'s table, `tables[k]`.
  void add_record_from(const std::vector<std::pair<const CsvTable*, std::pair<std::size_t, int>>>& fields, int line);

 private:
  std::deque<double> values_;  // row-major, in blocks (no reallocation of the whole); NaN where `others_` has the text
  std::vector<std::pair<std::size_t, std::string>> others_;  // (cell, text) of each field that is not a number, in order
  std::vector<int> text_index_;                       // per column: its index among the text columns, or -1
  std::vector<std::string> texts_;                    // row-major over the text columns
  int text_columns_ = 0;
  const std::string* other_text(std::size_t cell) const;
  void add_field(std::string_view text, std::size_t column);
};

/// Parses CSV text (`source` names it in messages); `text_columns` keep their text besides the id
/// columns (CsvTable::text).
CsvTable parse_csv(std::string_view text, const std::string& source, const std::vector<std::string>& text_columns = {});

/// Reads a CSV file (or standard input for "-"), a block at a time.
CsvTable read_csv_file(const std::string& path, const std::vector<std::string>& text_columns = {});

/// The instrument's standard uncertainty a + b * distance: a [um], b [um/m] (`--instrument a,b`).
struct InstrumentModel {
  double a_um = 0.0, b_um_per_m = 0.0;
};

/// A laser tracker's model as the options give it (`--tracker X,Y,Z --tracker-range A,B
/// --tracker-transverse C,D --tracker-k K`), for calibrate, validate and simulate.
struct TrackerOptions {
  std::optional<Eigen::Vector3d> station;     ///< [the points' unit] in the measuring frame; none: no tracker
  std::optional<Eigen::Vector2d> range;       ///< A, B: MPE of the range A + B d [um, um/m]
  std::optional<Eigen::Vector2d> transverse;  ///< C, D: MPE across the beam C + D d [um, um/m]
  double k = 2.0;                             ///< the MPEs' coverage factor
};

/// The tracker model of the --tracker options, or none when --tracker is not
/// given; throws UsageError ("COMMAND: --tracker-range: ...") for a missing or unphysical part.
std::optional<TrackerModel> tracker_from_options(const TrackerOptions& o, const std::string& command);

/// Measurements from a table with columns A0,A1,A-1 (commanded lengths [mm]) and x,y,z (measured
/// point [mm]), and one of: sxx,sxy,sxz,syy,syz,szz (the point's covariance [mm^2], positive
/// definite), sx,sy,sz or sigma [mm]; or, where the file gives none, the instrument model
/// (distance of the point from its frame's origin) or the tracker model; optional id.
/// `unit_mm` is the length of the file's unit in mm (`--points-unit`): the points and the
/// file's uncertainties are converted to mm before the instrument or tracker model applies.
std::vector<ToolPointMeasurement> measurements_from_csv(const CsvTable& t, const std::optional<InstrumentModel>& instrument,
                                                        const std::optional<TrackerModel>& tracker = std::nullopt,
                                                        double unit_mm = 1.0);

/// The index of a table's temperature column (`T`, or `t`), or -1. `measurements_from_csv`
/// stores its values [degC] as read in `temperature_deviation_K`: the caller subtracts the
/// reference temperature.
int temperature_column(const CsvTable& t);
/// The table's temperature columns: ("", T) for the single sensor's `T` (or `t`), or one
/// ("NAME", column) a `T_NAME` column in the header's order (the config's thermal.NAME, one an
/// element), stored in `temperature_deviation_K[j]` for the j-th. UsageError: both forms, more
/// than kMaxThermalTerms, a name twice.
std::vector<std::pair<std::string, int>> temperature_columns(const CsvTable& t);

/// The length unit of measured points (`--points-unit`, iso9283's `--unit`).
enum class LengthUnit { mm, m, in, um };
/// Every unit, in the order of members::points_units.
inline constexpr std::array<LengthUnit, 4> kLengthUnits{LengthUnit::mm, LengthUnit::m, LengthUnit::in, LengthUnit::um};
/// The unit's length in mm: 1, 1000, 25.4, 0.001.
double length_unit_mm(LengthUnit unit);

/// Measurements from two files as a shop has them, joined on their ids: the controller's log of
/// commanded lengths (columns id, A0, A1, A-1) and the instrument's export of measured points
/// (an id column named id, point or name, then x, y, z and any uncertainty columns of
/// `measurements_from_csv`; column names in any case), in the order of the poses file. Throws
/// UsageError for an id in one file only (the first few listed), an id given twice, or no id
/// column.
std::vector<ToolPointMeasurement> measurements_from_files(const CsvTable& poses, const CsvTable& points,
                                                          const std::optional<InstrumentModel>& instrument,
                                                          const std::optional<TrackerModel>& tracker, double unit_mm);

/// Commanded lengths A0,A1,A-1 [mm] of every row (a plan file).
std::vector<Eigen::Vector3d> commanded_from_csv(const CsvTable& t);

}  // namespace tricept::app
