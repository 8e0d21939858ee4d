/* migrations.c: the schema of the lab database as numbered migrations.
 * Migration k brings PRAGMA user_version from k-1 to k; each runs in its own
 * transaction with the version bump, so a crash leaves the old or the new
 * schema, never half of one. Append new migrations; never edit old ones. */
#include <stdio.h>
#include <string.h>

#include "db_internal.h"

#define NOW "(strftime('%Y-%m-%dT%H:%M:%fZ','now'))"

static const char *const migrations[] = {
    /* 1: the first schema */
    "CREATE TABLE subjects ("
    " id INTEGER PRIMARY KEY,"
    " code TEXT NOT NULL UNIQUE CHECK (length(code) BETWEEN 1 AND 64),"
    " name TEXT NOT NULL DEFAULT '',"
    " sex TEXT NOT NULL DEFAULT '' CHECK (sex IN ('', 'f', 'm', 'x')),"
    " birth_year INTEGER,"
    " mass REAL CHECK (mass IS NULL OR mass > 0),"
    " height REAL CHECK (height IS NULL OR height > 0),"
    " notes TEXT NOT NULL DEFAULT '',"
    " anthro_source TEXT NOT NULL DEFAULT 'default'"
    "   CHECK (anthro_source IN ('default', 'scaled', 'entered')),"
    " anthro_body_mass REAL,"
    " created TEXT NOT NULL DEFAULT " NOW ","
    " updated TEXT);"
    /* the 12 segments of model.md, segment = enum sl_segment_id */
    "CREATE TABLE anthropometrics ("
    " subject_id INTEGER NOT NULL REFERENCES subjects(id) ON DELETE CASCADE,"
    " segment INTEGER NOT NULL CHECK (segment BETWEEN 0 AND 11),"
    " length REAL NOT NULL CHECK (length > 0),"
    " com_x REAL NOT NULL, com_y REAL NOT NULL,"
    " mass REAL NOT NULL CHECK (mass > 0),"
    " inertia REAL NOT NULL CHECK (inertia > 0),"
    " PRIMARY KEY (subject_id, segment)) WITHOUT ROWID;"
    "CREATE TABLE trials ("
    " id INTEGER PRIMARY KEY,"
    " subject_id INTEGER NOT NULL REFERENCES subjects(id) ON DELETE RESTRICT,"
    " condition TEXT NOT NULL CHECK (condition IN ('overground', 'treadmill')),"
    " belt_speed REAL,"
    " footwear TEXT NOT NULL DEFAULT '',"
    " pattern TEXT NOT NULL DEFAULT '' CHECK (pattern IN ('', 'RFS', 'MFS', 'FFS')),"
    " notes TEXT NOT NULL DEFAULT '',"
    " created TEXT NOT NULL DEFAULT " NOW ","
    " status TEXT NOT NULL DEFAULT 'pending'"
    "   CHECK (status IN ('pending', 'analysed', 'no_strikes', 'failed')),"
    " reason TEXT NOT NULL DEFAULT '',"
    " pipeline_version TEXT,"
    " analysed TEXT);"
    "CREATE INDEX trials_subject ON trials(subject_id);"
    "CREATE TABLE trial_tags ("
    " trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,"
    " tag TEXT NOT NULL CHECK (length(tag) BETWEEN 1 AND 64),"
    " PRIMARY KEY (trial_id, tag)) WITHOUT ROWID;"
    "CREATE INDEX trial_tags_tag ON trial_tags(tag);"
    /* the processing parameters, versions and quality of the last analysis */
    "CREATE TABLE processing ("
    " trial_id INTEGER PRIMARY KEY REFERENCES trials(id) ON DELETE CASCADE,"
    " core_version TEXT NOT NULL,"
    " pipeline_version TEXT NOT NULL,"
    " params TEXT NOT NULL DEFAULT '{}',"
    " quality TEXT NOT NULL DEFAULT '{}',"
    " created TEXT NOT NULL DEFAULT " NOW ");"
    "CREATE TABLE trial_files ("
    " id INTEGER PRIMARY KEY,"
    " trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,"
    " name TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 200),"
    " size INTEGER NOT NULL CHECK (size >= 0),"
    " sha256 TEXT NOT NULL CHECK (length(sha256) = 64),"
    " created TEXT NOT NULL DEFAULT " NOW ","
    " data BLOB NOT NULL,"
    " UNIQUE (trial_id, name));"
    "CREATE TABLE strikes ("
    " id INTEGER PRIMARY KEY,"
    " trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,"
    " status INTEGER NOT NULL, reason TEXT NOT NULL DEFAULT '',"
    " foot INTEGER NOT NULL CHECK (foot IN (-1, 0, 1)),"
    " event_source INTEGER NOT NULL, plate INTEGER NOT NULL,"
    " onset REAL NOT NULL, onset_frame INTEGER NOT NULL,"
    " pre_impact_time REAL, toe_off REAL, stance_time REAL,"
    " si REAL, si_source INTEGER NOT NULL,"
    " pattern TEXT NOT NULL DEFAULT '' CHECK (pattern IN ('', 'RFS', 'MFS', 'FFS')),"
    " cop_onset REAL,"
    " has_force INTEGER NOT NULL, has_transient INTEGER NOT NULL,"
    " body_weight_n REAL, F_imp REAL, t_imp REAL, loading_rate REAL,"
    " avg_loading_rate REAL, active_peak REAL, t_active REAL, impulse_y REAL,"
    " points_present INTEGER NOT NULL,"
    " state BLOB," /* 52 little-endian doubles: points[13][2], velocities[13][2] */
    " fit_rms_mm REAL,"
    " excluded INTEGER NOT NULL DEFAULT 0 CHECK (excluded IN (0, 1)),"
    " label TEXT CHECK (label IS NULL OR label IN ('RFS', 'MFS', 'FFS')));"
    "CREATE INDEX strikes_trial ON strikes(trial_id);"
    /* variant = enum sl_pipe_variant */
    "CREATE TABLE indicators ("
    " strike_id INTEGER NOT NULL REFERENCES strikes(id) ON DELETE CASCADE,"
    " variant INTEGER NOT NULL CHECK (variant BETWEEN 0 AND 4),"
    " ok INTEGER NOT NULL, reason TEXT NOT NULL DEFAULT '',"
    " T REAL, Tc REAL, xi REAL, m_eff REAL, chi REAL, mu_c REAL, Tc_tilde REAL,"
    " vq_t REAL, vq_n REAL, imp_t REAL, imp_n REAL,"
    " meff_tt REAL, meff_tn REAL, meff_nt REAL, meff_nn REAL,"
    " T_plus REAL, l1 REAL, beta REAL,"
    " PRIMARY KEY (strike_id, variant)) WITHOUT ROWID;"
    "CREATE TABLE users ("
    " id INTEGER PRIMARY KEY,"
    " name TEXT NOT NULL UNIQUE CHECK (length(name) BETWEEN 1 AND 64),"
    " role TEXT NOT NULL CHECK (role IN ('admin', 'member', 'viewer')),"
    " pw_hash TEXT NOT NULL,"
    " created TEXT NOT NULL DEFAULT " NOW ");"
    "CREATE TABLE sessions ("
    " hash TEXT PRIMARY KEY," /* SHA-256 of the cookie secret */
    " user_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,"
    " csrf TEXT NOT NULL,"
    " created TEXT NOT NULL DEFAULT " NOW ","
    " expires INTEGER NOT NULL) WITHOUT ROWID;"
    "CREATE TABLE tokens ("
    " id INTEGER PRIMARY KEY,"
    " user_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,"
    " name TEXT NOT NULL DEFAULT '',"
    " prefix TEXT NOT NULL,"
    " hash TEXT NOT NULL UNIQUE," /* SHA-256 of the secret */
    " created TEXT NOT NULL DEFAULT " NOW ","
    " last_used TEXT);"
    "CREATE TABLE audit ("
    " id INTEGER PRIMARY KEY,"
    " at TEXT NOT NULL DEFAULT " NOW ","
    " user_id INTEGER REFERENCES users(id) ON DELETE SET NULL,"
    " user_name TEXT,"
    " action TEXT NOT NULL, entity TEXT NOT NULL, entity_id INTEGER,"
    " detail TEXT NOT NULL DEFAULT '');",
    /* 2: indexes for the strike filters and sorts of large labs (100k strikes:
     * counts from an index instead of a table scan; SI and pattern orders) */
    "CREATE INDEX strikes_excluded ON strikes(excluded, trial_id, onset);"
    "CREATE INDEX strikes_pattern ON strikes(coalesce(label, pattern), excluded);"
    "CREATE INDEX strikes_si ON strikes(excluded, si);"
    "CREATE INDEX strikes_foot ON strikes(foot, excluded);"
    "CREATE INDEX trials_created ON trials(created);",
    /* 3: uploads staged while their bodies arrive (uploads.c): the parts in
     * arrival order, moved to trial_files by the upload's transaction */
    "CREATE TABLE uploads ("
    " id INTEGER PRIMARY KEY,"
    " trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,"
    " name TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 200),"
    " received INTEGER NOT NULL DEFAULT 0 CHECK (received >= 0),"
    " created TEXT NOT NULL DEFAULT " NOW ");"
    "CREATE TABLE upload_parts ("
    " id INTEGER PRIMARY KEY,"
    " upload_id INTEGER NOT NULL REFERENCES uploads(id) ON DELETE CASCADE,"
    " data BLOB NOT NULL);"
    "CREATE INDEX upload_parts_upload ON upload_parts(upload_id, id);"
    "CREATE INDEX uploads_trial ON uploads(trial_id);",
    /* 4: failed logins per client address (logins.c), shared by every
     * server process on the database and kept across restarts */
    "CREATE TABLE login_failures ("
    " address TEXT PRIMARY KEY,"
    " fails INTEGER NOT NULL CHECK (fails >= 0),"
    " first INTEGER NOT NULL,"
    " blocked_until INTEGER NOT NULL DEFAULT 0) WITHOUT ROWID;",
    /* 5: API tokens may expire (NULL: never) */
    "ALTER TABLE tokens ADD COLUMN expires TEXT;",
    /* 6: static calibration trials (a subject's anatomical landmarks, used for
     * the joint centres of its running trials) */
    ("ALTER TABLE trials ADD COLUMN kind TEXT NOT NULL DEFAULT 'running'"
     " CHECK (kind IN ('running', 'static'));"), /* one element (clang's -Wstring-concatenation) */
};

#define NMIGRATION ((int)(sizeof migrations / sizeof migrations[0]))

int sl_db_schema_version(void) {
    return NMIGRATION;
}

static int run(sl_db *db, const char *sql, sl_error *err, const char *what) {
    char *msg = NULL;
    int rc = sqlite3_exec(db->h, sql, NULL, NULL, &msg);
    if (rc != SQLITE_OK) {
        sl_error_set(err, (rc & 0xff) == SQLITE_BUSY ? SL_DB_EBUSY : SL_EIO, "", "%s: %s", what,
                     msg ? msg : sqlite3_errstr(rc));
        sqlite3_free(msg);
        return err ? err->code : SL_EIO;
    }
    return SL_OK;
}

int sl_db_migrate(sl_db *db, sl_error *err) {
    int v = sl_db_user_version(db);
    if (v < 0)
        return sl_error_set(err, SL_EIO, "db", "cannot read the schema version of %s",
                            sqlite3_db_filename(db->h, "main"));
    if (v > NMIGRATION)
        return sl_error_set(err, SL_ERANGE, "db",
                            "database schema version %d is newer than this strikelab (%d)", v,
                            NMIGRATION);
    while (v < NMIGRATION) {
        int ret = run(db, "BEGIN IMMEDIATE", err, "starting a migration");
        if (ret != SL_OK)
            return ret;
        /* re-read under the write lock: another process may have migrated */
        int now = sl_db_user_version(db);
        if (now != v) {
            run(db, "ROLLBACK", NULL, "");
            v = now;
            continue;
        }
        char what[64], bump[64];
        snprintf(what, sizeof what, "migration %d", v + 1);
        snprintf(bump, sizeof bump, "PRAGMA user_version = %d", v + 1);
        ret = run(db, migrations[v], err, what);
        if (ret == SL_OK)
            ret = run(db, bump, err, what);
        if (ret == SL_OK)
            ret = run(db, "COMMIT", err, what);
        if (ret != SL_OK) {
            run(db, "ROLLBACK", NULL, "");
            return ret;
        }
        v++;
    }
    return SL_OK;
}
