#pragma once
/// \file
/// The machine's history as a database (docs/history.md): one record a calibration or an
/// acceptance test, kept over time. SQLite (a file) by default, PostgreSQL (`postgresql://...`,
/// libpq) for a fleet: the same schema, the same statements, one transaction a command.

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tricept::app {

/// One record as stored. The numbers live in `payload` (JSON, each number in its shortest exact
/// form); the tables `deviations` and `figures` repeat them for SQL queries of one's own.
struct HistoryRecord {
  long long id = 0;
  std::string machine;       ///< the machine's ID, as the user gives it
  std::string date;          ///< when measured: YYYY-MM-DDTHH:MM (UTC, or as given)
  std::string kind;          ///< calibration, validate, iso9283, iso230-2, iso230-4
  std::string source;        ///< the file it was added from, as given
  std::string sha256;        ///< that file's SHA-256: the same file is never added twice
  std::string tool_version;  ///< tricept-unc's version that added it
  std::string added;         ///< when added (UTC)
  std::optional<std::string> removed;  ///< when removed (UTC): kept, not lost
  std::string payload;       ///< JSON: what the trend reads (app/history.cpp)
  std::string content;       ///< the file as added, whole (a calibrated config: the trend's spec reads it)
  /// For the tables: each deviation's (name, role "identified" or "considered", value or none,
  /// standard uncertainty), each figure's (name, number or none, text).
  struct Deviation {
    std::string name, role;
    std::optional<double> value;
    double standard_uncertainty = 0.0;
  };
  struct Figure {
    std::string name;
    std::optional<double> value;
    std::string text;
  };
  std::vector<Deviation> deviations;
  std::vector<Figure> figures;
};

/// The schema's version this build writes; an older database is migrated on its first write, a
/// newer one is refused.
inline constexpr int kHistorySchemaVersion = 1;

/// A history database. Every method is one transaction; errors throw UsageError (a file that is
/// not a history database, an unknown record, the same file twice: exit 2) or OutputError (the
/// database could not be written: exit 5), each one line naming the database.
class HistoryDb {
 public:
  /// Opens `where` (a file for SQLite, or a `postgresql://` or `postgres://` connection URI).
  /// With `create`, a missing SQLite file is made (and `*created` set); without, a missing one is
  /// refused. The schema is made or migrated in the same transaction as the first write.
  static std::unique_ptr<HistoryDb> open(const std::string& where, bool create, bool* created = nullptr);
  virtual ~HistoryDb() = default;

  /// Adds a record (its id set from the database); refuses a file whose SHA-256 is stored.
  virtual long long add(const HistoryRecord& r) = 0;
  /// The records of `machine` (all machines when empty) in date order, the removed ones with
  /// `with_removed`; `payload` and `content` are left empty unless `with_payload`.
  virtual std::vector<HistoryRecord> list(const std::string& machine, bool with_removed, bool with_payload) = 0;
  /// One record, whole; refuses an unknown id.
  virtual HistoryRecord get(long long id) = 0;
  /// Marks a record removed (kept in the database); refuses an unknown or removed one.
  virtual void remove(long long id) = 0;
  /// The schema's version stored.
  virtual int schema_version() = 0;
  /// "SQLite FILE" or "PostgreSQL URI" (without its password), for messages.
  const std::string& name() const { return name_; }

 protected:
  std::string name_;
};

/// True for a PostgreSQL connection URI.
bool is_postgresql_uri(const std::string& where);
/// The database as messages, documents and the report name it: a PostgreSQL URI with its
/// password (user:PASSWORD@, password=...) as ***; a file's name as it is.
std::string redacted_database(const std::string& where);

}  // namespace tricept::app
