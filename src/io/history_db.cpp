// The history database: the statements once (SqlHistoryDb), over two connections that run them
// (SQLite's C API, libpq). docs/history.md has the schema.
#include "io/history_db.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <variant>

#include "io/errors.hpp"
#include "io/output.hpp"

#if TRICEPT_WITH_POSTGRESQL
#include <libpq-fe.h>
#endif

namespace tricept::app {
namespace {

using Param = std::variant<std::nullptr_t, long long, double, std::string>;
using Row = std::vector<std::optional<std::string>>;

/// A connection that runs one statement with its parameters ($1, $2, ... in order) and returns
/// its rows as text; errors throw (UsageError or OutputError) with the database's name.
class Connection {
 public:
  virtual ~Connection() = default;
  virtual std::vector<Row> run(const std::string& sql, const std::vector<Param>& params = {}) = 0;
  /// Starts a transaction that holds the database's write lock until commit or rollback.
  virtual void begin_write() = 0;
  /// The tables of the database (the user's schema), by name.
  virtual std::vector<std::string> tables() = 0;
  /// The DDL of the records' id column.
  virtual const char* id_column() const = 0;
  /// True when the last failed statement broke a unique constraint.
  bool unique_violation = false;
};

// ---- SQLite ----

class SqliteConnection final : public Connection {
 public:
  SqliteConnection(const std::string& path, bool create, bool* created) : name_("history database " + path) {
    const bool existed = std::filesystem::exists(path);
    if (!existed && !create) throw UsageError(name_ + ": no such file (history add makes it)");
    const int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_FULLMUTEX;
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw OutputError(name_ + ": cannot open: " + why);
    }
    if (created) *created = !existed;
    sqlite3_busy_timeout(db_, 30000);  // another process's transaction: wait for it (30 s)
    sqlite3_extended_result_codes(db_, 1);
    try {
      run("PRAGMA foreign_keys = ON", {});
      // WAL: readers never block the writer, a killed writer leaves the last committed state.
      const std::vector<Row> mode = run("PRAGMA journal_mode = WAL", {});
      if (mode.empty() || !mode[0][0] || *mode[0][0] != "wal") throw OutputError(name_ + ": cannot use a write-ahead log");
      run("PRAGMA synchronous = FULL", {});
    } catch (...) {  // a file that is not a database: the handle closed (no destructor runs here)
      sqlite3_close(db_);
      db_ = nullptr;
      throw;
    }
  }
  ~SqliteConnection() override { sqlite3_close(db_); }

  std::vector<Row> run(const std::string& sql, const std::vector<Param>& params) override {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) fail(sqlite3_extended_errcode(db_));
    struct Finalize {
      sqlite3_stmt* s;
      ~Finalize() { sqlite3_finalize(s); }
    } guard{st};
    for (std::size_t i = 0; i < params.size(); ++i) {
      const int k = static_cast<int>(i) + 1;
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::nullptr_t>) sqlite3_bind_null(st, k);
            else if constexpr (std::is_same_v<T, long long>) sqlite3_bind_int64(st, k, v);
            else if constexpr (std::is_same_v<T, double>) sqlite3_bind_double(st, k, v);
            else sqlite3_bind_text(st, k, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
          },
          params[i]);
    }
    std::vector<Row> rows;
    for (;;) {
      const int rc = sqlite3_step(st);
      if (rc == SQLITE_DONE) break;
      if (rc != SQLITE_ROW) fail(rc);
      Row row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const unsigned char* t = sqlite3_column_text(st, c);
        if (t)
          row.emplace_back(std::string(reinterpret_cast<const char*>(t), static_cast<std::size_t>(sqlite3_column_bytes(st, c))));
        else
          row.emplace_back(std::nullopt);
      }
      rows.push_back(std::move(row));
    }
    return rows;
  }
  void begin_write() override { run("BEGIN IMMEDIATE", {}); }
  std::vector<std::string> tables() override {
    std::vector<std::string> names;
    for (const Row& r : run("SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'", {}))
      names.push_back(r[0].value_or(""));
    return names;
  }
  const char* id_column() const override { return "id INTEGER PRIMARY KEY AUTOINCREMENT"; }

 private:
  [[noreturn]] void fail(int rc) {
    // The system's reason beside SQLite's ("disk I/O error (No space left on device)").
    const int e = sqlite3_system_errno(db_);
    const std::string why = std::string(sqlite3_errmsg(db_)) + (e != 0 && (rc & 0xff) != SQLITE_CONSTRAINT ? std::string(" (") + std::strerror(e) + ")" : "");
    unique_violation = rc == SQLITE_CONSTRAINT_UNIQUE || rc == SQLITE_CONSTRAINT_PRIMARYKEY;
    const int primary = rc & 0xff;
    if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT)
      throw UsageError(name_ + ": " + why + ": not a history database (left as it is)");
    if (primary == SQLITE_CONSTRAINT) throw UsageError(name_ + ": " + why);
    throw OutputError(name_ + ": " + why);
  }
  std::string name_;
  sqlite3* db_ = nullptr;
};

// ---- PostgreSQL ----

#if TRICEPT_WITH_POSTGRESQL
class PgConnection final : public Connection {
 public:
  explicit PgConnection(const std::string& uri) : name_("history database " + redacted_database(uri)) {
    conn_ = PQconnectdb(uri.c_str());
    if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
      std::string why = conn_ ? PQerrorMessage(conn_) : "out of memory";
      while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
      for (char& ch : why)
        if (ch == '\n') ch = ' ';
      PQfinish(conn_);
      conn_ = nullptr;
      throw OutputError(name_ + ": cannot connect: " + why);
    }
    try {
      run("SET client_min_messages = warning", {});
    } catch (...) {
      PQfinish(conn_);
      conn_ = nullptr;
      throw;
    }
  }
  ~PgConnection() override { PQfinish(conn_); }

  std::vector<Row> run(const std::string& sql, const std::vector<Param>& params) override {
    std::vector<std::string> text(params.size());
    std::vector<const char*> values(params.size(), nullptr);
    for (std::size_t i = 0; i < params.size(); ++i) {
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::nullptr_t>) return;
            else if constexpr (std::is_same_v<T, long long>) text[i] = std::to_string(v);
            else if constexpr (std::is_same_v<T, double>) text[i] = exact_number(v);
            else text[i] = v;
            values[i] = text[i].c_str();
          },
          params[i]);
    }
    PGresult* res = PQexecParams(conn_, sql.c_str(), static_cast<int>(params.size()), nullptr, values.data(), nullptr, nullptr, 0);
    struct Clear {
      PGresult* r;
      ~Clear() { PQclear(r); }
    } guard{res};
    const ExecStatusType st = PQresultStatus(res);
    if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) {
      const char* state = PQresultErrorField(res, PG_DIAG_SQLSTATE);
      std::string why = PQresultErrorField(res, PG_DIAG_MESSAGE_PRIMARY) ? PQresultErrorField(res, PG_DIAG_MESSAGE_PRIMARY) : PQerrorMessage(conn_);
      unique_violation = state && std::string(state) == "23505";
      if (state && std::string(state).rfind("23", 0) == 0) throw UsageError(name_ + ": " + why);
      throw OutputError(name_ + ": " + why);
    }
    std::vector<Row> rows;
    for (int r = 0; r < PQntuples(res); ++r) {
      Row row;
      for (int c = 0; c < PQnfields(res); ++c)
        row.emplace_back(PQgetisnull(res, r, c) ? std::nullopt : std::optional<std::string>(PQgetvalue(res, r, c)));
      rows.push_back(std::move(row));
    }
    return rows;
  }
  void begin_write() override {
    run("BEGIN", {});
    run("SELECT pg_advisory_xact_lock(727143)", {});  // one writer at a time, the schema's creation included
  }
  std::vector<std::string> tables() override {
    std::vector<std::string> names;
    for (const Row& r : run("SELECT table_name FROM information_schema.tables WHERE table_schema = current_schema()", {}))
      names.push_back(r[0].value_or(""));
    return names;
  }
  const char* id_column() const override { return "id BIGSERIAL PRIMARY KEY"; }

 private:
  std::string name_;
  PGconn* conn_ = nullptr;
};
#endif

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

/// The schema's statements of each version, from none (docs/history.md).
std::vector<std::string> migration(int to, const Connection& c) {
  if (to == 1)
    return {"CREATE TABLE tricept_schema (version INTEGER NOT NULL)",
            std::string("CREATE TABLE records (") + c.id_column() +
                ", machine TEXT NOT NULL, date TEXT NOT NULL, kind TEXT NOT NULL, source TEXT NOT NULL,"
                " sha256 TEXT NOT NULL UNIQUE, tool_version TEXT NOT NULL, added TEXT NOT NULL, removed TEXT, payload TEXT NOT NULL,"
                " content TEXT NOT NULL)",
            "CREATE INDEX records_by_machine ON records (machine, date)",
            "CREATE TABLE deviations (record_id BIGINT NOT NULL REFERENCES records (id), name TEXT NOT NULL, role TEXT NOT NULL,"
            " value DOUBLE PRECISION, standard_uncertainty DOUBLE PRECISION NOT NULL, PRIMARY KEY (record_id, name))",
            "CREATE TABLE figures (record_id BIGINT NOT NULL REFERENCES records (id), name TEXT NOT NULL,"
            " value DOUBLE PRECISION, text TEXT NOT NULL, PRIMARY KEY (record_id, name))",
            "INSERT INTO tricept_schema (version) VALUES (1)"};
  return {};
}

/// TRICEPT_HISTORY_TEST_PAUSE_MS: sleeps that long inside add's transaction, after the record's
/// row and before its deviations, so that tests/history/faults.sh can kill -9 the process there
/// (and find the database without the record). Unset, nothing.
void pause_for_the_kill_test() {
  if (const char* ms = std::getenv("TRICEPT_HISTORY_TEST_PAUSE_MS"); ms && *ms) {
    std::fputs("history: paused in add's transaction\n", stderr);
    std::this_thread::sleep_for(std::chrono::milliseconds(std::atoi(ms)));
  }
}

const char* const kColumns = "id, machine, date, kind, source, sha256, tool_version, added, removed";

HistoryRecord record_of(Row&& r) {
  HistoryRecord h;
  const auto take = [&](std::size_t k) { return k < r.size() && r[k] ? std::move(*r[k]) : std::string(); };
  const std::string id = take(0);
  h.id = id.empty() ? 0 : std::stoll(id);
  h.machine = take(1);
  h.date = take(2);
  h.kind = take(3);
  h.source = take(4);
  h.sha256 = take(5);
  h.tool_version = take(6);
  h.added = take(7);
  h.removed = std::move(r[8]);
  h.payload = take(9);
  h.content = take(10);
  return h;
}

/// The records' statements, once for both databases.
class SqlHistoryDb final : public HistoryDb {
 public:
  SqlHistoryDb(std::unique_ptr<Connection> c, std::string name) : c_(std::move(c)) { name_ = std::move(name); }

  long long add(const HistoryRecord& r) override {
    return write([&] {
      const std::vector<Row> same = c_->run("SELECT id, removed FROM records WHERE sha256 = $1", {r.sha256});
      if (!same.empty())
        throw UsageError(name_ + ": " + r.source + " is stored already, as record " + same[0][0].value_or("?") +
                         (same[0][1] ? " (removed)" : "") + " (the same SHA-256)");
      const std::vector<Row> id = c_->run(
          "INSERT INTO records (machine, date, kind, source, sha256, tool_version, added, removed, payload, content)"
          " VALUES ($1, $2, $3, $4, $5, $6, $7, NULL, $8, $9) RETURNING id",
          {r.machine, r.date, r.kind, r.source, r.sha256, r.tool_version, utc_now(), r.payload, r.content});
      const long long n = std::stoll(id.at(0).at(0).value_or("0"));
      pause_for_the_kill_test();
      for (const HistoryRecord::Deviation& d : r.deviations)
        c_->run("INSERT INTO deviations (record_id, name, role, value, standard_uncertainty) VALUES ($1, $2, $3, $4, $5)",
                {n, d.name, d.role, d.value ? Param(*d.value) : Param(nullptr), d.standard_uncertainty});
      for (const HistoryRecord::Figure& f : r.figures)
        c_->run("INSERT INTO figures (record_id, name, value, text) VALUES ($1, $2, $3, $4)",
                {n, f.name, f.value ? Param(*f.value) : Param(nullptr), f.text});
      return n;
    });
  }

  std::vector<HistoryRecord> list(const std::string& machine, bool with_removed, bool with_payload) override {
    ensure_readable();
    std::string sql = std::string("SELECT ") + kColumns + (with_payload ? ", payload, content" : "") + " FROM records WHERE 1 = 1";
    std::vector<Param> params;
    if (!machine.empty()) {
      sql += " AND machine = $1";
      params.emplace_back(machine);
    }
    if (!with_removed) sql += " AND removed IS NULL";
    sql += " ORDER BY date, id";
    std::vector<HistoryRecord> out;
    for (Row& r : c_->run(sql, params)) out.push_back(record_of(std::move(r)));
    return out;
  }

  HistoryRecord get(long long id) override {
    ensure_readable();
    std::vector<Row> rows = c_->run(std::string("SELECT ") + kColumns + ", payload, content FROM records WHERE id = $1", {id});
    if (rows.empty()) throw UsageError(name_ + ": no record " + std::to_string(id));
    return record_of(std::move(rows[0]));
  }

  void remove(long long id) override {
    write([&] {
      const std::vector<Row> rows = c_->run("SELECT removed FROM records WHERE id = $1", {id});
      if (rows.empty()) throw UsageError(name_ + ": no record " + std::to_string(id));
      if (rows[0][0]) throw UsageError(name_ + ": record " + std::to_string(id) + " was removed already, on " + *rows[0][0]);
      c_->run("UPDATE records SET removed = $1 WHERE id = $2", {utc_now(), id});
      return 0LL;
    });
  }

  int schema_version() override {
    ensure_readable();
    return version();
  }

 private:
  int version() {
    const std::vector<Row> v = c_->run("SELECT version FROM tricept_schema", {});
    if (v.size() != 1 || !v[0][0]) throw UsageError(name_ + ": its schema's version is missing: not a history database (left as it is)");
    return std::stoi(*v[0][0]);
  }
  /// The schema as this build reads it: refuses a database of other tables or of a newer schema.
  /// Returns false for an empty one (nothing stored yet).
  bool check_schema() {
    const std::vector<std::string> t = c_->tables();
    const bool ours = std::find(t.begin(), t.end(), "tricept_schema") != t.end();
    if (!ours && !t.empty()) throw UsageError(name_ + ": holds other tables (" + t[0] + ", ...): not a history database (left as it is)");
    if (!ours) return false;
    const int v = version();
    if (v > kHistorySchemaVersion)
      throw UsageError(name_ + ": schema version " + std::to_string(v) + " is newer than this tricept-unc's (" +
                       std::to_string(kHistorySchemaVersion) + "): update tricept-unc");
    return true;
  }
  void ensure_readable() {
    if (!check_schema()) throw UsageError(name_ + ": empty: nothing stored yet (history add stores a record)");
    if (version() < kHistorySchemaVersion)
      throw UsageError(name_ + ": schema version " + std::to_string(version()) + " (history add migrates it to " +
                       std::to_string(kHistorySchemaVersion) + ")");
  }
  /// One write transaction: the schema made or migrated first, then `body`; rolled back when
  /// anything throws.
  template <class Body>
  long long write(Body body) {
    c_->begin_write();
    try {
      const int from = check_schema() ? version() : 0;
      for (int v = from + 1; v <= kHistorySchemaVersion; ++v) {
        for (const std::string& s : migration(v, *c_)) c_->run(s, {});
        if (v > 1) c_->run("UPDATE tricept_schema SET version = $1", {static_cast<long long>(v)});
      }
      const long long n = body();
      c_->run("COMMIT", {});
      return n;
    } catch (...) {
      try {
        c_->run("ROLLBACK", {});
      } catch (...) {
      }
      throw;
    }
  }
  std::unique_ptr<Connection> c_;
};

}  // namespace

std::string redacted_database(const std::string& where) {
  if (!is_postgresql_uri(where)) return where;
  std::string s = where;
  // user:password@host
  const std::size_t scheme = s.find("://") + 3;
  const std::size_t at = s.find('@', scheme);
  const std::size_t slash = s.find('/', scheme);
  if (at != std::string::npos && (slash == std::string::npos || at < slash)) {
    const std::size_t colon = s.find(':', scheme);
    if (colon != std::string::npos && colon < at) s.replace(colon + 1, at - colon - 1, "***");
  }
  // ...?password=...&...
  for (std::size_t k = s.find("password="); k != std::string::npos; k = s.find("password=", k + 12)) {
    const std::size_t from = k + 9, to = s.find('&', from);
    s.replace(from, (to == std::string::npos ? s.size() : to) - from, "***");
  }
  return s;
}

bool is_postgresql_uri(const std::string& where) {
  return where.rfind("postgresql://", 0) == 0 || where.rfind("postgres://", 0) == 0;
}

std::unique_ptr<HistoryDb> HistoryDb::open(const std::string& where, bool create, bool* created) {
  if (where.empty()) throw UsageError("history: --db is empty");
  if (created) *created = false;
  if (is_postgresql_uri(where)) {
#if TRICEPT_WITH_POSTGRESQL
    auto c = std::make_unique<PgConnection>(where);
    return std::make_unique<SqlHistoryDb>(std::move(c), "history database " + redacted_database(where));
#else
    throw UsageError("history: " + where + ": this tricept-unc was built without PostgreSQL (libpq-dev; TRICEPT_WITH_POSTGRESQL)");
#endif
  }
  auto c = std::make_unique<SqliteConnection>(where, create, created);
  return std::make_unique<SqlHistoryDb>(std::move(c), "history database " + where);
}

}  // namespace tricept::app
