#!/usr/bin/env python3
"""The history database under concurrency and faults (issue 57, docs/history.md), SQLite or a
real PostgreSQL server that this script starts itself (initdb and pg_ctl in a temporary folder,
a Unix socket there, stopped at the end):

- 2 processes x 50 `history add` at once: 100 records, none lost, ids unique;
- `kill -9` inside add's transaction (TRICEPT_HISTORY_TEST_PAUSE_MS): no record, no orphan
  row, and the same file adds whole afterwards;
- a schema newer than the tool's is refused (exit 2), the database left as it is.

    check_database.py TRICEPT_UNC WORK_DIR sqlite|postgresql DATA_DIR
exit 0 when all hold, 77 when the PostgreSQL server is not installed (ctest: skipped), else 1.
"""
import glob
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

cli, work, backend, data_dir = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []
# A calibrated config to add (the deviated machine measured at 200 poses).
calibrated, meas = os.path.join(work, "calibrated.yaml"), os.path.join(work, "meas.csv")
subprocess.run([cli, "simulate", "-c", f"{data_dir}/tricept-full.yaml", "--truth", f"{data_dir}/tricept-full-deviated.yaml", "--poses", "200",
                "--seed", "2", "--out", meas], check=True, capture_output=True)
subprocess.run([cli, "calibrate", meas, "-c", f"{data_dir}/tricept-full.yaml", "--force", "--out", calibrated], check=True, capture_output=True)


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(*args, env=None):
    return subprocess.run([cli, *args], capture_output=True, text=True, env=env)


server = None
if backend == "postgresql":
    bins = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
    if not bins:
        print("skipped: no PostgreSQL server (Debian: apt-get install postgresql)")
        sys.exit(77)
    bindir = os.path.dirname(bins[-1])
    # The cluster in a folder of its own under the system's temporary folder: the build folder's
    # parents may be closed to the postgres user (a clone in a 0700 mktemp folder), and a Unix
    # socket's path must be short.
    import tempfile
    pgroot = tempfile.mkdtemp(prefix="tricept-pg-")
    data, sock = os.path.join(pgroot, "data"), os.path.join(pgroot, "sock")
    os.makedirs(sock)
    as_user = []
    if os.geteuid() == 0:  # initdb refuses root: the cluster is the postgres user's
        as_user = ["runuser", "-u", "postgres", "--"]
        for d in (pgroot, sock):
            shutil.chown(d, "postgres")
    port = str(40000 + os.getpid() % 20000)

    def step(args):
        p = subprocess.run(as_user + args, capture_output=True, text=True)
        if p.returncode != 0:
            print(f"FAIL {' '.join(args[:1])}: exit {p.returncode}: {p.stdout.strip()} {p.stderr.strip()}")
            shutil.rmtree(pgroot, ignore_errors=True)
            sys.exit(1)

    step([os.path.join(bindir, "initdb"), "-D", data, "-U", "postgres", "--auth=trust", "-E", "UTF8"])
    step([os.path.join(bindir, "pg_ctl"), "-D", data, "-w", "-l", os.path.join(pgroot, "pg.log"), "-o",
          f"-k {sock} -p {port} -c listen_addresses=''", "start"])
    server = (as_user, bindir, data)
    db = f"postgresql://postgres@/postgres?host={sock}&port={port}"
else:
    db = os.path.join(work, "history.sqlite")


def sql(query, where=None):
    """The first column of the first row of `query` on the database (or on `where`, SQLite)."""
    if backend == "sqlite":
        con = sqlite3.connect(where or db)
        row = con.execute(query).fetchone()
        con.commit()
        con.close()
        return str(row[0]) if row else ""
    out = subprocess.run([os.path.join(bindir, "psql"), "-h", sock, "-p", port, "-U", "postgres", "-d", "postgres", "-tAc", query],
                         capture_output=True, text=True, check=True).stdout
    return out.strip().splitlines()[0] if out.strip() else ""

try:
    # Records to add: 100 evaluated tests' documents, each its own (a distinct SHA-256).
    files = []
    for k in range(100):
        path = os.path.join(work, f"validate-{k}.json")
        with open(path, "w") as f:
            json.dump({"command": "validate", "validation": {"mean_d2": 3.0 + k / 1000.0, "verdict": "holds"}}, f)
        files.append(path)
    first = run("history", "add", files[0], "--machine", "M", "--date", "2026-01-01", "--db", db)
    check(first.returncode == 0, f"the first add makes the database ({first.stderr.strip()})")
    # Two writers at once, 49 and 50 adds.
    script = "for f in \"$@\"; do \"$0\" history add \"$f\" --machine M --date 2026-01-02 --db '" + db + "' >/dev/null || exit 1; done"
    t0 = time.monotonic()
    a = subprocess.Popen(["bash", "-c", script, cli, *files[1:50]])
    b = subprocess.Popen(["bash", "-c", script, cli, *files[50:]])
    check(a.wait() == 0 and b.wait() == 0, "2 processes x 50 adds at once: every add succeeded")
    seconds = time.monotonic() - t0
    listed = run("history", "list", "--machine", "M", "--json", "--db", db)
    records = json.loads(listed.stdout)["records"] if listed.returncode == 0 else []
    ids = [r["id"] for r in records]
    check(len(records) == 100 and len(set(ids)) == 100, f"100 records, ids unique (found {len(records)}; {seconds:.2f} s for 99 adds)")

    # kill -9 inside add's transaction.
    env = dict(os.environ, TRICEPT_HISTORY_TEST_PAUSE_MS="20000")
    p = subprocess.Popen([cli, "history", "add", calibrated, "--machine", "M", "--date", "2026-02-01", "--db", db],
                         stderr=subprocess.PIPE, text=True, env=env)
    line = p.stderr.readline()
    check("paused in add's transaction" in line, "the add reached its transaction")
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    after = json.loads(run("history", "list", "--json", "--db", db).stdout)["records"]
    check(len(after) == 100, f"after kill -9: no partial record ({len(after)} records)")
    orphans = sql("SELECT count(*) FROM deviations WHERE record_id NOT IN (SELECT id FROM records)")
    check(orphans == "0", f"no orphan deviation ({orphans})")
    if backend == "sqlite":
        check(sql("PRAGMA integrity_check") == "ok", "SQLite's integrity check")
    again = run("history", "add", calibrated, "--machine", "M", "--date", "2026-02-01", "--json", "--db", db)
    check(again.returncode == 0, f"the same file adds whole afterwards ({again.stderr.strip()})")
    # (PostgreSQL's sequence does not give back the killed transaction's id: the record's own.)
    new_id = str(json.loads(again.stdout)["record"]["id"]) if again.returncode == 0 else "0"
    shown = json.loads(run("history", "show", new_id, "--json", "--db", db).stdout)["record"] if again.returncode == 0 else {}
    check(shown.get("kind") == "calibration" and len(shown.get("payload", {}).get("identified", [])) > 0, "the record is whole")

    # Bound parameters, never SQL text: a machine ID of quotes and SQL is stored as it is.
    evil = "M'); DROP TABLE records; --"
    r = run("history", "add", files[0].replace("validate-0", "validate-0"), "--machine", evil, "--db", db)
    check(r.returncode == 2 and "stored already" in r.stderr, "the same file under another machine: refused")
    odd = os.path.join(work, "odd.json")
    with open(odd, "w") as f:
        json.dump({"command": "validate", "validation": {"mean_d2": 2.5}}, f)
    r = run("history", "add", odd, "--machine", evil, "--date", "2026-02-02", "--db", db)
    listed = json.loads(run("history", "list", "--machine", evil, "--json", "--db", db).stdout)["records"]
    check(r.returncode == 0 and len(listed) == 1 and listed[0]["machine"] == evil and sql("SELECT count(*) FROM records") == "102",
          "a machine ID of SQL is stored as it is, the table intact")

    if backend == "sqlite":
        # A full disk (the file size limit, SIGXFSZ ignored: writes fail with EFBIG): exit 5 in
        # one line, the transaction rolled back, and the add succeeds once there is room.
        import resource
        big = os.path.join(work, "big.json")
        with open(big, "w") as f:
            json.dump({"command": "validate", "validation": {"mean_d2": 3.0}, "padding": "x" * 2_000_000}, f)
        size = os.path.getsize(db) + os.path.getsize(db + "-wal") if os.path.exists(db + "-wal") else os.path.getsize(db)

        def limit():
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (size + 65536, size + 65536))

        p = subprocess.run([cli, "history", "add", big, "--machine", "M", "--date", "2026-02-03", "--db", db], capture_output=True, text=True,
                           preexec_fn=limit)
        check(p.returncode == 5 and p.stderr.count("\n") == 1, f"a full disk: exit 5 in one line ({p.returncode}: {p.stderr.strip()})")
        check(sql("SELECT count(*) FROM records") == "102" and sql("PRAGMA integrity_check") == "ok", "and nothing written")
        r = run("history", "add", big, "--machine", "M", "--date", "2026-02-03", "--db", db)
        check(r.returncode == 0 and sql("SELECT count(*) FROM records") == "103", "room again: the add succeeds")

    if backend == "postgresql":
        # A password in the URI (the throwaway server trusts local connections and ignores it) is
        # never printed: not in a document, a message, a table or the report.
        secret = "s3cret-Pw"
        with_pw = db.replace("postgresql://postgres@", f"postgresql://postgres:{secret}@") + f"&password={secret}"
        outs = []
        for args in (["history", "add", os.path.join(work, "odd.json"), "--machine", "P", "--db", with_pw],
                     ["history", "list", "--json", "--db", with_pw], ["history", "trend", "--machine", "M", "--json", "--db", with_pw],
                     ["history", "show", "999999", "--db", with_pw], ["history", "list", "--db", with_pw.replace(port, "1")]):
            r = run(*args)
            outs.append(r.stdout + r.stderr)
        page = os.path.join(work, "report.html")
        r = run("report", "--mc-trials", "1000", "--out", page, "--history", with_pw, "--machine", "M")
        outs.append(r.stdout + r.stderr + (open(page).read() if r.returncode == 0 else ""))
        check(r.returncode == 0, f"report --history on PostgreSQL ({r.stderr.strip()[:200]})")
        check(all(secret not in o for o in outs), "the URI's password never printed (documents, messages, the report)")
        check("***" in outs[1], "the database named with its password as ***")

    # A newer schema: refused, left as it is.
    count = sql("SELECT count(*) FROM records")
    sql("UPDATE tricept_schema SET version = 99")
    r = run("history", "add", calibrated, "--machine", "N", "--date", "2026-03-01", "--db", db)
    check(r.returncode == 2 and "newer than this tricept-unc" in r.stderr and r.stderr.count("\n") == 1,
          f"a newer schema refused in one line ({r.stderr.strip()})")
    r = run("history", "list", "--db", db)
    check(r.returncode == 2 and "newer than this tricept-unc" in r.stderr, "and not read")
    check(sql("SELECT count(*) FROM records") == count and sql("SELECT version FROM tricept_schema") == "99", "the database left as it is")
finally:
    if server:
        as_user, bindir, data = server
        subprocess.run(as_user + [os.path.join(bindir, "pg_ctl"), "-D", data, "-m", "immediate", "stop"], capture_output=True)
        shutil.rmtree(pgroot, ignore_errors=True)

print(f"check_database ({backend}): {len(failures)} failures")
sys.exit(1 if failures else 0)
