/* migrations.c: the schema of the lab database as numbered migrations.
 * Migration k brings the schema version from k-1 to k (SQLite: PRAGMA
 * user_version; PostgreSQL: the table schema_version); each runs in its own
 * transaction with the version bump, so a crash leaves the old or the new
 * schema, never half of one. Append new migrations; never edit old ones.
 * Each migration has a SQLite text and a PostgreSQL text; on PostgreSQL
 * migrations 1..SL_DB_PG_BASELINE_VERSION are one baseline (schema_pg.c),
 * so their PostgreSQL text is NULL here. Every later migration gives both. */
#include <stdio.h>
#include <string.h>

#include "db_internal.h"

#define NOW "(strftime('%Y-%m-%dT%H:%M:%fZ','now'))"
/* A migration that starts with REBUILD rebuilds a table that others refer
 * to: it runs with foreign keys off (a DROP TABLE would otherwise cascade)
 * and PRAGMA foreign_key_check must find nothing before it commits. */
#define REBUILD "/* rebuild */ "

struct migration {
    const char *sqlite; /* never edited once released */
    const char *pg;     /* NULL for 1..SL_DB_PG_BASELINE_VERSION (the baseline) */
};

/* migration 13's mapping of the stored SI sources (the same on both engines) */
#define SI_ORIGIN_UPDATE                                                                           \
    "UPDATE strikes SET si_source = 5 WHERE si_source = 4 AND EXISTS (SELECT 1 FROM trials t"      \
    " JOIN trials st ON st.subject_id = t.subject_id AND st.kind = 'static'"                       \
    " WHERE t.id = strikes.trial_id);"                                                             \
    "UPDATE strikes SET si_source = 0, status = CASE WHEN status = 0 THEN 1 ELSE status END,"      \
    " si = NULL, pattern = '',"                                                                    \
    " reason = 'no SI: stored before the SI sources were checked, its SI came from a foot strike"  \
    " angle with no standing reference (not a measurement); analyse the trial again'"              \
    " WHERE si_source = 4;"                                                                        \
    "UPDATE strikes SET si_source = 2 WHERE si_source = 3;"                                        \
    "UPDATE strikes SET si_origin = CASE si_source WHEN 1 THEN 'cop' WHEN 2 THEN 'stated'"         \
    " WHEN 5 THEN 'fsa_static' ELSE 'none' END;"

static const struct migration migrations[] = {
    /* 1: the first schema */
    {"CREATE TABLE subjects ("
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
     NULL},
    /* 2: indexes for the strike filters and sorts of large labs (100k strikes:
     * counts from an index instead of a table scan; SI and pattern orders) */
    {"CREATE INDEX strikes_excluded ON strikes(excluded, trial_id, onset);"
    "CREATE INDEX strikes_pattern ON strikes(coalesce(label, pattern), excluded);"
    "CREATE INDEX strikes_si ON strikes(excluded, si);"
    "CREATE INDEX strikes_foot ON strikes(foot, excluded);"
    "CREATE INDEX trials_created ON trials(created);",
     NULL},
    /* 3: uploads staged while their bodies arrive (uploads.c): the parts in
     * arrival order, moved to trial_files by the upload's transaction */
    {"CREATE TABLE uploads ("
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
     NULL},
    /* 4: failed logins per client address (logins.c), shared by every
     * server process on the database and kept across restarts */
    {"CREATE TABLE login_failures ("
    " address TEXT PRIMARY KEY,"
    " fails INTEGER NOT NULL CHECK (fails >= 0),"
    " first INTEGER NOT NULL,"
    " blocked_until INTEGER NOT NULL DEFAULT 0) WITHOUT ROWID;",
     NULL},
    /* 5: API tokens may expire (NULL: never) */
    {"ALTER TABLE tokens ADD COLUMN expires TEXT;",
     NULL},
    /* 6: static calibration trials (a subject's anatomical landmarks, used for
     * the joint centres of its running trials) */
    {("ALTER TABLE trials ADD COLUMN kind TEXT NOT NULL DEFAULT 'running'"
     " CHECK (kind IN ('running', 'static'));"),
     NULL},
    /* 7: the standard error of each strike's SI from the centre-of-pressure
     * fit at onset (issue 10; NULL for strikes stored before, and for SIs
     * not from the COP) */
    {"ALTER TABLE strikes ADD COLUMN si_sd REAL;",
     NULL},
    /* 8: conditions are free text (1-64 characters), not only overground /
     * treadmill. SQLite cannot change a CHECK in place: the table is rebuilt
     * (SQLite's "making other kinds of table schema changes" procedure) with
     * every row and id, so the foreign keys of trial_tags, processing,
     * trial_files, strikes and uploads still hold; the runner turns foreign
     * keys off around it and checks them before the commit. */
    {(REBUILD "CREATE TABLE trials_new ("
    " id INTEGER PRIMARY KEY,"
    " subject_id INTEGER NOT NULL REFERENCES subjects(id) ON DELETE RESTRICT,"
    " condition TEXT NOT NULL CHECK (length(condition) BETWEEN 1 AND 64),"
    " belt_speed REAL,"
    " footwear TEXT NOT NULL DEFAULT '',"
    " pattern TEXT NOT NULL DEFAULT '' CHECK (pattern IN ('', 'RFS', 'MFS', 'FFS')),"
    " notes TEXT NOT NULL DEFAULT '',"
    " created TEXT NOT NULL DEFAULT " NOW ","
    " status TEXT NOT NULL DEFAULT 'pending'"
    "   CHECK (status IN ('pending', 'analysed', 'no_strikes', 'failed')),"
    " reason TEXT NOT NULL DEFAULT '',"
    " pipeline_version TEXT,"
    " analysed TEXT,"
    " kind TEXT NOT NULL DEFAULT 'running' CHECK (kind IN ('running', 'static')));"
    "INSERT INTO trials_new (id, subject_id, condition, belt_speed, footwear, pattern, notes,"
    " created, status, reason, pipeline_version, analysed, kind)"
    " SELECT id, subject_id, condition, belt_speed, footwear, pattern, notes, created, status,"
    " reason, pipeline_version, analysed, kind FROM trials;"
    "DROP TABLE trials;"
    "ALTER TABLE trials_new RENAME TO trials;"
    "CREATE INDEX trials_subject ON trials(subject_id);"
    "CREATE INDEX trials_created ON trials(created);"),
     NULL},
    /* 9: curation that survives re-analysis (strike_edits.c) and ids that are
     * never reused. strike_ids holds the highest strike id ever given
     * (strikes.id has no AUTOINCREMENT, and rebuilding the table would
     * cascade through indicators): new strikes take last + 1. strike_edits
     * are the lab's corrections, replayed in id order on every analysis,
     * each naming its strike by foot and onset; the exclusions and labels
     * already stored become edits so the next re-analysis keeps them.
     * idempotency: the first answer to a POST with an Idempotency-Key. */
    {"CREATE TABLE strike_ids (one INTEGER PRIMARY KEY CHECK (one = 1),"
    " last INTEGER NOT NULL CHECK (last >= 0));"
    "INSERT INTO strike_ids VALUES (1, (SELECT coalesce(max(id), 0) FROM strikes));"
    "CREATE TABLE strike_edits ("
    " id INTEGER PRIMARY KEY AUTOINCREMENT,"
    " trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,"
    " action TEXT NOT NULL CHECK (action IN ('exclude', 'label', 'move', 'delete', 'add')),"
    " foot INTEGER NOT NULL CHECK (foot IN (-1, 0, 1)),"
    " onset REAL," /* the strike edited (NULL for add) */
    " new_onset REAL, new_toe_off REAL,"
    " new_plate INTEGER CHECK (new_plate IS NULL OR new_plate >= -1),"
    " excluded INTEGER CHECK (excluded IS NULL OR excluded IN (0, 1)),"
    " label TEXT CHECK (label IS NULL OR label IN ('RFS', 'MFS', 'FFS')),"
    " matched INTEGER NOT NULL DEFAULT 1 CHECK (matched IN (0, 1)),"
    " note TEXT NOT NULL DEFAULT '',"
    " user_id INTEGER REFERENCES users(id) ON DELETE SET NULL,"
    " created TEXT NOT NULL DEFAULT " NOW ");"
    "CREATE INDEX strike_edits_trial ON strike_edits(trial_id, id);"
    "INSERT INTO strike_edits (trial_id, action, foot, onset, excluded)"
    " SELECT trial_id, 'exclude', foot, onset, 1 FROM strikes WHERE excluded = 1 ORDER BY id;"
    "INSERT INTO strike_edits (trial_id, action, foot, onset, label)"
    " SELECT trial_id, 'label', foot, onset, label FROM strikes WHERE label IS NOT NULL"
    " ORDER BY id;"
    "CREATE TABLE idempotency ("
    " user_id INTEGER NOT NULL," /* 0: open mode */
    " key TEXT NOT NULL CHECK (length(key) BETWEEN 1 AND 200),"
    " method TEXT NOT NULL, path TEXT NOT NULL,"
    " body_sha256 TEXT NOT NULL,"
    " status INTEGER NOT NULL, type TEXT NOT NULL DEFAULT '', location TEXT NOT NULL DEFAULT '',"
    " body BLOB NOT NULL,"
    " created INTEGER NOT NULL," /* unix s */
    " PRIMARY KEY (user_id, key)) WITHOUT ROWID;"
    "CREATE INDEX idempotency_created ON idempotency(created);"
    "CREATE INDEX trial_files_sha256 ON trial_files(sha256);"
    /* 1: the strike's events were given by a user edit (move, add) */
    "ALTER TABLE strikes ADD COLUMN edited INTEGER NOT NULL DEFAULT 0 CHECK (edited IN (0, 1));",
     NULL},
    /* 10: marker maps stored by the lab (marker_maps.c, issue 11): a map
     * belongs to the lab (subject_id NULL; at most one of them the lab
     * default) or to one subject (at most one per subject); document is the
     * map's JSON as `strikelab analyze --map` reads it. trial_marker_maps:
     * the map an upload named explicitly for its trial. Timestamps and ids
     * come from the code (portable: no strftime, no rowid). */
    {("CREATE TABLE marker_maps ("
     " id INTEGER PRIMARY KEY,"
     " name TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 64),"
     " subject_id INTEGER REFERENCES subjects(id) ON DELETE CASCADE,"
     " is_default INTEGER NOT NULL DEFAULT 0 CHECK (is_default IN (0, 1)),"
     " document TEXT NOT NULL,"
     " created TEXT NOT NULL, updated TEXT NOT NULL,"
     " created_by INTEGER REFERENCES users(id) ON DELETE SET NULL,"
     " updated_by INTEGER REFERENCES users(id) ON DELETE SET NULL,"
     " CHECK (is_default = 0 OR subject_id IS NULL));"
     "CREATE UNIQUE INDEX marker_maps_lab_default ON marker_maps(is_default)"
     " WHERE is_default = 1;"
     "CREATE UNIQUE INDEX marker_maps_subject ON marker_maps(subject_id)"
     " WHERE subject_id IS NOT NULL;"
     "CREATE UNIQUE INDEX marker_maps_lab_name ON marker_maps(name) WHERE subject_id IS NULL;"
     "CREATE TABLE trial_marker_maps ("
     " trial_id INTEGER PRIMARY KEY REFERENCES trials(id) ON DELETE CASCADE,"
     " map_id INTEGER NOT NULL REFERENCES marker_maps(id) ON DELETE CASCADE);"
     "CREATE INDEX trial_marker_maps_map ON trial_marker_maps(map_id);"),
     ("CREATE TABLE marker_maps ("
      " id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,"
      " name TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 64),"
      " subject_id BIGINT REFERENCES subjects(id) ON DELETE CASCADE,"
      " is_default BIGINT NOT NULL DEFAULT 0 CHECK (is_default IN (0, 1)),"
      " document TEXT NOT NULL,"
      " created TEXT NOT NULL, updated TEXT NOT NULL,"
      " created_by BIGINT REFERENCES users(id) ON DELETE SET NULL,"
      " updated_by BIGINT REFERENCES users(id) ON DELETE SET NULL,"
      " CHECK (is_default = 0 OR subject_id IS NULL));"
      "CREATE UNIQUE INDEX marker_maps_lab_default ON marker_maps(is_default)"
      " WHERE is_default = 1;"
      "CREATE UNIQUE INDEX marker_maps_subject ON marker_maps(subject_id)"
      " WHERE subject_id IS NOT NULL;"
      "CREATE UNIQUE INDEX marker_maps_lab_name ON marker_maps(name) WHERE subject_id IS NULL;"
      "CREATE TABLE trial_marker_maps ("
      " trial_id BIGINT PRIMARY KEY REFERENCES trials(id) ON DELETE CASCADE,"
      " map_id BIGINT NOT NULL REFERENCES marker_maps(id) ON DELETE CASCADE);"
      "CREATE INDEX trial_marker_maps_map ON trial_marker_maps(map_id);")},
    /* 11: the analysis queue (jobs.c): batches of re-analysis, one job per trial */
    {("CREATE TABLE job_batches ("
     " id INTEGER PRIMARY KEY,"
     " kind TEXT NOT NULL CHECK (kind IN ('trial', 'subject', 'all', 'outdated')),"
     " target_id INTEGER,"
     " pipeline_version TEXT NOT NULL,"
     " total INTEGER NOT NULL DEFAULT 0,"
     " requested_by INTEGER REFERENCES users(id) ON DELETE SET NULL,"
     " created TEXT NOT NULL);"
     "CREATE TABLE jobs ("
     " id INTEGER PRIMARY KEY,"
     " batch_id INTEGER NOT NULL REFERENCES job_batches(id) ON DELETE CASCADE,"
     " trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,"
     " state TEXT NOT NULL DEFAULT 'queued'"
     "   CHECK (state IN ('queued', 'running', 'done', 'failed')),"
     " attempts INTEGER NOT NULL DEFAULT 0,"
     " worker TEXT NOT NULL DEFAULT '',"
     " lease_until TEXT,"
     " created TEXT NOT NULL, started TEXT, finished TEXT,"
     " error TEXT NOT NULL DEFAULT '',"
     " unmatched INTEGER NOT NULL DEFAULT 0);"
     "CREATE INDEX jobs_state ON jobs(state, id);"
     "CREATE INDEX jobs_batch ON jobs(batch_id, state);"
     "CREATE INDEX jobs_trial ON jobs(trial_id);"),
     ("CREATE TABLE job_batches ("
      " id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,"
      " kind TEXT NOT NULL CHECK (kind IN ('trial', 'subject', 'all', 'outdated')),"
      " target_id BIGINT,"
      " pipeline_version TEXT NOT NULL,"
      " total BIGINT NOT NULL DEFAULT 0,"
      " requested_by BIGINT REFERENCES users(id) ON DELETE SET NULL,"
      " created TEXT NOT NULL);"
      "CREATE TABLE jobs ("
      " id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,"
      " batch_id BIGINT NOT NULL REFERENCES job_batches(id) ON DELETE CASCADE,"
      " trial_id BIGINT NOT NULL REFERENCES trials(id) ON DELETE CASCADE,"
      " state TEXT NOT NULL DEFAULT 'queued'"
      "   CHECK (state IN ('queued', 'running', 'done', 'failed')),"
      " attempts BIGINT NOT NULL DEFAULT 0,"
      " worker TEXT NOT NULL DEFAULT '',"
      " lease_until TEXT,"
      " created TEXT NOT NULL, started TEXT, finished TEXT,"
      " error TEXT NOT NULL DEFAULT '',"
      " unmatched BIGINT NOT NULL DEFAULT 0);"
      "CREATE INDEX jobs_state ON jobs(state, id);"
      "CREATE INDEX jobs_batch ON jobs(batch_id, state);"
      "CREATE INDEX jobs_trial ON jobs(trial_id);")},
    /* 12 (issue 16): no secret at rest, and staged uploads owned by the
     * server that writes them. Token creations kept for an Idempotency-Key
     * replay held the token's secret: dropped (a replay of them now finds
     * nothing, as after 24 h). Sessions' CSRF tokens are derived from the
     * cookie's secret (sessions.c): the stored ones are blanked. servers:
     * one row per running `strikelab serve` (servers.c), its lease renewed
     * every few seconds; uploads.server_id: the server that stages it (NULL:
     * from before, no owner left). */
    {("DELETE FROM idempotency WHERE path = '/api/v1/tokens';"
      "UPDATE sessions SET csrf = '';"
      "CREATE TABLE servers ("
      " id INTEGER PRIMARY KEY,"
      " host TEXT NOT NULL,"
      " pid INTEGER NOT NULL,"
      " started INTEGER NOT NULL," /* unix s */
      " seen INTEGER NOT NULL);"  /* unix s: the lease's last renewal */
      "ALTER TABLE uploads ADD COLUMN server_id INTEGER;"
      "CREATE INDEX uploads_server ON uploads(server_id);"),
     ("DELETE FROM idempotency WHERE path = '/api/v1/tokens';"
      "UPDATE sessions SET csrf = '';"
      "CREATE TABLE servers ("
      " id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,"
      " host TEXT NOT NULL,"
      " pid BIGINT NOT NULL,"
      " started BIGINT NOT NULL,"
      " seen BIGINT NOT NULL);"
      "ALTER TABLE uploads ADD COLUMN server_id BIGINT;"
      "CREATE INDEX uploads_server ON uploads(server_id);")},
    /* 13: indicators of a variant whose upper body is estimated from the
     * posture prior (core/pipeline/stage_upper_body.c), with their 5-95 % range */
    {("ALTER TABLE indicators ADD COLUMN upper_body_estimated INTEGER NOT NULL DEFAULT 0"
      "  CHECK (upper_body_estimated IN (0, 1));"
      "ALTER TABLE indicators ADD COLUMN tc_lo REAL;"
      "ALTER TABLE indicators ADD COLUMN tc_hi REAL;"
      "ALTER TABLE indicators ADD COLUMN meff_lo REAL;"
      "ALTER TABLE indicators ADD COLUMN meff_hi REAL;"
      "ALTER TABLE indicators ADD COLUMN muc_lo REAL;"
      "ALTER TABLE indicators ADD COLUMN muc_hi REAL;"),
     ("ALTER TABLE indicators ADD COLUMN upper_body_estimated BIGINT NOT NULL DEFAULT 0"
      "  CHECK (upper_body_estimated IN (0, 1));"
      "ALTER TABLE indicators ADD COLUMN tc_lo DOUBLE PRECISION;"
      "ALTER TABLE indicators ADD COLUMN tc_hi DOUBLE PRECISION;"
      "ALTER TABLE indicators ADD COLUMN meff_lo DOUBLE PRECISION;"
      "ALTER TABLE indicators ADD COLUMN meff_hi DOUBLE PRECISION;"
      "ALTER TABLE indicators ADD COLUMN muc_lo DOUBLE PRECISION;"
      "ALTER TABLE indicators ADD COLUMN muc_hi DOUBLE PRECISION;")},
    /* 14 (issue 17): where each
     * strike's SI comes from as the closed list's name, the measured SI
     * before it is limited to the sole and its range. Stored rows keep a
     * meaning: "pattern" (3) becomes stated (2); "kinematic" (4) becomes
     * fsa_static (5) where the subject has a static trial (the standing
     * reference the server analyses with), else the SI had no reference: no
     * SI (none, status no_si where it was ok, no SI and no measured pattern)
     * with a reason saying so. The
     * raw SI and range of stored rows are unknown (NULL) until re-analysed
     * (docs/server.md). */
    {("ALTER TABLE strikes ADD COLUMN si_origin TEXT NOT NULL DEFAULT 'none'"
     " CHECK (si_origin IN ('none', 'cop', 'stated', 'fsa_static', 'fsa_trial'));"
     "ALTER TABLE strikes ADD COLUMN si_raw REAL;"
     "ALTER TABLE strikes ADD COLUMN si_lo REAL;"
     "ALTER TABLE strikes ADD COLUMN si_hi REAL;" SI_ORIGIN_UPDATE),
     ("ALTER TABLE strikes ADD COLUMN si_origin TEXT NOT NULL DEFAULT 'none'"
      " CHECK (si_origin IN ('none', 'cop', 'stated', 'fsa_static', 'fsa_trial'));"
      "ALTER TABLE strikes ADD COLUMN si_raw DOUBLE PRECISION;"
      "ALTER TABLE strikes ADD COLUMN si_lo DOUBLE PRECISION;"
      "ALTER TABLE strikes ADD COLUMN si_hi DOUBLE PRECISION;" SI_ORIGIN_UPDATE)},
    /* 15 (issue 17): the plausibility gates of
     * every strike (bits of strikelab/gates.h, their reasons in words, whether
     * the pre-impact velocity is resolved: NULL no state), a user's acceptance
     * of an implausible strike, and 'accept' among the edits that replay it
     * (SQLite: the edits' table rebuilt for its CHECK, rows and ids kept) */
    {("ALTER TABLE strikes ADD COLUMN gates INTEGER NOT NULL DEFAULT 0;"
      "ALTER TABLE strikes ADD COLUMN gate_text TEXT NOT NULL DEFAULT '';"
      "ALTER TABLE strikes ADD COLUMN velocity_resolved INTEGER"
      " CHECK (velocity_resolved IS NULL OR velocity_resolved IN (0, 1));"
      "ALTER TABLE strikes ADD COLUMN accepted INTEGER NOT NULL DEFAULT 0"
      " CHECK (accepted IN (0, 1));"
      "CREATE TABLE strike_edits_14 ("
      " id INTEGER PRIMARY KEY AUTOINCREMENT,"
      " trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,"
      " action TEXT NOT NULL"
      "   CHECK (action IN ('exclude', 'label', 'move', 'delete', 'add', 'accept')),"
      " foot INTEGER NOT NULL CHECK (foot IN (-1, 0, 1)),"
      " onset REAL,"
      " new_onset REAL, new_toe_off REAL,"
      " new_plate INTEGER CHECK (new_plate IS NULL OR new_plate >= -1),"
      " excluded INTEGER CHECK (excluded IS NULL OR excluded IN (0, 1)),"
      " label TEXT CHECK (label IS NULL OR label IN ('RFS', 'MFS', 'FFS')),"
      " matched INTEGER NOT NULL DEFAULT 1 CHECK (matched IN (0, 1)),"
      " note TEXT NOT NULL DEFAULT '',"
      " user_id INTEGER REFERENCES users(id) ON DELETE SET NULL,"
      " created TEXT NOT NULL DEFAULT " NOW ");"
      "INSERT INTO strike_edits_14 (id, trial_id, action, foot, onset, new_onset, new_toe_off,"
      " new_plate, excluded, label, matched, note, user_id, created)"
      " SELECT id, trial_id, action, foot, onset, new_onset, new_toe_off, new_plate, excluded,"
      " label, matched, note, user_id, created FROM strike_edits;"
      "DROP TABLE strike_edits;"
      "ALTER TABLE strike_edits_14 RENAME TO strike_edits;"
      "CREATE INDEX strike_edits_trial ON strike_edits(trial_id, id);"),
     ("ALTER TABLE strikes ADD COLUMN gates BIGINT NOT NULL DEFAULT 0;"
      "ALTER TABLE strikes ADD COLUMN gate_text TEXT NOT NULL DEFAULT '';"
      "ALTER TABLE strikes ADD COLUMN velocity_resolved BIGINT"
      " CHECK (velocity_resolved IS NULL OR velocity_resolved IN (0, 1));"
      "ALTER TABLE strikes ADD COLUMN accepted BIGINT NOT NULL DEFAULT 0"
      " CHECK (accepted IN (0, 1));"
      "ALTER TABLE strike_edits DROP CONSTRAINT strike_edits_action_check;"
      "ALTER TABLE strike_edits ADD CONSTRAINT strike_edits_action_check"
      " CHECK (action IN ('exclude', 'label', 'move', 'delete', 'add', 'accept'));")},
    /* 16 (issues 17, 20): a trial's analysis settings, as the person set them
     * on the trial page or at upload (a JSON object: analyse_walking,
     * vertical_axis, kin_cutoff_hz, force_cutoff_hz, force_threshold_n;
     * server/http/http_body.c checks them): "{}" keeps every default */
    {("ALTER TABLE trials ADD COLUMN settings TEXT NOT NULL DEFAULT '{}';"),
     ("ALTER TABLE trials ADD COLUMN settings TEXT NOT NULL DEFAULT '{}';")},
    /* 17 (issue 18): two figures of each strike that `strikelab analyze`
     * wrote and the server did not keep: the foot strike angle (deg, to the
     * reference quality.fsa_reference names) and the onset of the file's
     * own event (C3D EVENT, s) matched to the strike. Rows stored before
     * have NULL (null in the document) until re-analysed. */
    {("ALTER TABLE strikes ADD COLUMN foot_strike_angle_deg REAL;"
      "ALTER TABLE strikes ADD COLUMN file_event_onset REAL;"),
     ("ALTER TABLE strikes ADD COLUMN foot_strike_angle_deg DOUBLE PRECISION;"
      "ALTER TABLE strikes ADD COLUMN file_event_onset DOUBLE PRECISION;")},
    /* 18 (issue 21): PostgreSQL's data version, for the answers a server
     * keeps per connection (db.c's sl_db_memo_*; SQLite has its own,
     * SQLITE_FCNTL_DATA_VERSION, so nothing there). data_version's one row
     * moves in every transaction that writes a table a kept answer may
     * read, by anyone (this server, another, psql, TRUNCATE): a statement
     * trigger on each such table notes the transaction once
     * (a row of data_version_bumps, by its id: its one row is found by the
     * key, not by a scan of rows dead since the last vacuum; unlogged: it is
     * empty at rest; a transaction-local setting says the row is there)
     * and a deferred trigger on that row moves the counter at commit, in
     * the same transaction as the data, so a reader sees the new counter
     * exactly when it sees the new data; the row is locked only while its
     * writer commits. The two functions run as their owner (SECURITY
     * DEFINER, on the schema they were made in). Not triggered (no kept
     * answer reads them, and most are written on every request or lease):
     * sessions, tokens, login_failures, servers, uploads, upload_parts,
     * idempotency, audit, jobs, job_batches. docs/deploy.md "Issue 21",
     * PostgreSQL. */
    {"SELECT 1;" /* nothing on SQLite */,
     ("CREATE TABLE data_version (one INTEGER PRIMARY KEY CHECK (one = 1), v BIGINT NOT NULL);"
      "INSERT INTO data_version (one, v) VALUES (1, 1);"
      "CREATE UNLOGGED TABLE data_version_bumps (tx BIGINT PRIMARY KEY);"
      "CREATE FUNCTION data_version_note() RETURNS trigger LANGUAGE plpgsql AS $$"
      " BEGIN" /* again: the statements of a cascade queue theirs at once */
      "  IF current_setting('strikelab.data_version_noted', true) = 'on' THEN RETURN NULL; END IF;"
      "  PERFORM set_config('strikelab.data_version_noted', 'on', true);"
      "  INSERT INTO data_version_bumps (tx) VALUES (txid_current());"
      "  RETURN NULL;"
      " END $$;"
      "CREATE FUNCTION data_version_bump() RETURNS trigger LANGUAGE plpgsql AS $$"
      " BEGIN"
      "  UPDATE data_version SET v = v + 1;"
      "  DELETE FROM data_version_bumps WHERE tx = NEW.tx;"
      "  RETURN NULL;"
      " END $$;"
      "CREATE CONSTRAINT TRIGGER data_version_bump AFTER INSERT ON data_version_bumps"
      " DEFERRABLE INITIALLY DEFERRED FOR EACH ROW EXECUTE FUNCTION data_version_bump();"
      "DO $$ DECLARE t TEXT; BEGIN"
      " FOREACH t IN ARRAY ARRAY['subjects', 'anthropometrics', 'trials', 'trial_tags',"
      "  'processing', 'trial_files', 'strikes', 'indicators', 'strike_ids', 'strike_edits',"
      "  'users', 'marker_maps', 'trial_marker_maps'] LOOP"
      "  EXECUTE format('CREATE TRIGGER data_version AFTER INSERT OR UPDATE OR DELETE OR"
      " TRUNCATE ON %I FOR EACH STATEMENT WHEN (current_setting(''strikelab.data_version_noted'',"
      " true) IS DISTINCT FROM ''on'') EXECUTE FUNCTION data_version_note()', t);"
      " END LOOP;"
      /* run as the schema's owner, on its own schema: a role allowed to
       * write a table but not data_version still writes */
      " EXECUTE format('ALTER FUNCTION data_version_note() SECURITY DEFINER"
      " SET search_path = %I, pg_catalog', current_schema());"
      " EXECUTE format('ALTER FUNCTION data_version_bump() SECURITY DEFINER"
      " SET search_path = %I, pg_catalog', current_schema());"
      " END $$;")},
};

#define NMIGRATION ((int)(sizeof migrations / sizeof migrations[0]))

_Static_assert(SL_DB_PG_BASELINE_VERSION <= NMIGRATION,
               "the PostgreSQL baseline stands for released migrations only");

int sl_db_schema_version(void) {
    return NMIGRATION;
}

/* Every migration after the baseline has both texts: checked on every
 * engine, so one written for SQLite alone fails its first test run. */
static int check_table(sl_error *err) {
    for (int i = 0; i < NMIGRATION; i++) {
        int after = i >= SL_DB_PG_BASELINE_VERSION;
        if (!migrations[i].sqlite || (after && !migrations[i].pg) ||
            (!after && migrations[i].pg))
            return sl_error_set(err, SL_EINVAL, "db",
                                "internal: migration %d must have a SQLite and, after %d, a "
                                "PostgreSQL text",
                                i + 1, SL_DB_PG_BASELINE_VERSION);
    }
    return SL_OK;
}

/* The PostgreSQL schema of migrations 1..SL_DB_PG_BASELINE_VERSION, when
 * this build has PostgreSQL (schema_pg.c). */
static const char *pg_baseline(void) {
#ifdef SL_HAVE_LIBPQ
    return sl_db_pg_baseline;
#else
    return NULL;
#endif
}

static int run(sl_db *db, const char *sql, sl_error *err, const char *what) {
    int rc = sl_sql_exec(db->h, sql);
    if (rc != SL_SQL_OK) {
        sl_error_set(err, rc == SL_SQL_BUSY ? SL_DB_EBUSY : SL_EIO, "", "%s: %s", what,
                     sl_sql_errmsg(db->h));
        return err ? err->code : (rc == SL_SQL_BUSY ? SL_DB_EBUSY : SL_EIO);
    }
    return SL_OK;
}

/* One integer of a one-row query, -1 on any failure. */
static int64_t query_int(sl_db *db, const char *sql) {
    sl_sql_stmt *st = NULL;
    if (sl_sql_prepare(db->h, sql, &st) != SL_SQL_OK)
        return -1;
    int64_t v = sl_sql_step(st) == SL_SQL_ROW ? sl_sql_col_int64(st, 0) : -1;
    sl_sql_finalize(st);
    return v;
}

int sl_db_user_version(sl_db *db) {
    if (sl_sql_engine(db->h) == SL_SQL_POSTGRES) {
        int64_t has = query_int(db, "SELECT CASE WHEN to_regclass('schema_version') IS NULL"
                                    " THEN 0 ELSE 1 END");
        if (has <= 0)
            return (int)has; /* 0: a fresh database, -1: failure */
        return (int)query_int(db, "SELECT coalesce(max(version), 0) FROM schema_version");
    }
    return (int)query_int(db, "PRAGMA user_version");
}

/* SQLite: the rows PRAGMA foreign_key_check reports (-1 on failure). */
static int foreign_key_violations(sl_db *db) {
    sl_sql_stmt *st = NULL;
    if (sl_sql_prepare(db->h, "PRAGMA foreign_key_check", &st) != SL_SQL_OK)
        return -1;
    int n = 0, rc;
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW)
        n++;
    sl_sql_finalize(st);
    return rc == SL_SQL_DONE ? n : -1;
}

static int migrate_sqlite(sl_db *db, sl_error *err) {
    int v = sl_db_user_version(db);
    if (v < 0)
        return sl_error_set(err, SL_EIO, "db", "cannot read the schema version: %s",
                            sl_sql_errmsg(db->h));
    if (v > NMIGRATION)
        return sl_error_set(err, SL_ERANGE, "db",
                            "database schema version %d is newer than this strikelab (%d)", v,
                            NMIGRATION);
    while (v < NMIGRATION) {
        const char *text = migrations[v].sqlite;
        int rebuild = !strncmp(text, REBUILD, strlen(REBUILD));
        if (rebuild) { /* outside a transaction, where the pragma has effect */
            int ret = run(db, "PRAGMA foreign_keys = OFF", err, "a table rebuild");
            if (ret != SL_OK)
                return ret;
        }
        int rc = sl_sql_begin_write(db->h);
        if (rc != SL_SQL_OK) {
            int ret = sl_error_set(err, rc == SL_SQL_BUSY ? SL_DB_EBUSY : SL_EIO, "",
                                   "starting a migration: %s", sl_sql_errmsg(db->h));
            if (rebuild)
                run(db, "PRAGMA foreign_keys = ON", NULL, "");
            return ret;
        }
        /* re-read under the write lock: another process may have migrated */
        int now = sl_db_user_version(db);
        if (now != v) {
            sl_sql_rollback(db->h);
            if (rebuild)
                run(db, "PRAGMA foreign_keys = ON", NULL, "");
            if (now < 0)
                return sl_error_set(err, SL_EIO, "db", "cannot read the schema version");
            v = now;
            if (v > NMIGRATION)
                return sl_error_set(err, SL_ERANGE, "db",
                                    "database schema version %d is newer than this strikelab (%d)",
                                    v, NMIGRATION);
            continue;
        }
        char what[64], bump[64];
        snprintf(what, sizeof what, "migration %d", v + 1);
        snprintf(bump, sizeof bump, "PRAGMA user_version = %d", v + 1);
        int ret = run(db, text, err, what);
        if (ret == SL_OK && rebuild) {
            int bad = foreign_key_violations(db);
            if (bad != 0)
                ret = sl_error_set(err, SL_EIO, "db",
                                   "%s: %d rows would lose their foreign key; not migrated",
                                   what, bad);
        }
        if (ret == SL_OK)
            ret = run(db, bump, err, what);
        if (ret == SL_OK)
            ret = run(db, "COMMIT", err, what);
        if (ret != SL_OK)
            sl_sql_rollback(db->h);
        if (rebuild)
            run(db, "PRAGMA foreign_keys = ON", NULL, "");
        if (ret != SL_OK)
            return ret;
        v++;
    }
    return SL_OK;
}

/* PostgreSQL: the version is the one row of schema_version. Each step runs
 * under the write lock (sl_sql_begin_write: concurrent servers migrate one
 * at a time) in one transaction with its version bump: a fresh database
 * gets the baseline (= migrations 1..SL_DB_PG_BASELINE_VERSION), then the
 * PostgreSQL text of each later migration. */
static int migrate_pg_step(sl_db *db, int *done, sl_error *err) {
    static const char q_set[] = "INSERT INTO schema_version (version) VALUES (?1)";
    *done = 0;
    int ret = run(db, "CREATE TABLE IF NOT EXISTS schema_version (version BIGINT NOT NULL)", err,
                  "creating schema_version");
    if (ret != SL_OK)
        return ret;
    int v = sl_db_user_version(db);
    if (v < 0)
        return sl_error_set(err, SL_EIO, "db", "cannot read the schema version: %s",
                            sl_sql_errmsg(db->h));
    if (v > NMIGRATION)
        return sl_error_set(err, SL_ERANGE, "db",
                            "database schema version %d is newer than this strikelab (%d)", v,
                            NMIGRATION);
    if (v == NMIGRATION) {
        *done = 1;
        return SL_OK;
    }
    char what[64];
    const char *text;
    int to;
    if (v == 0) {
        text = pg_baseline();
        to = SL_DB_PG_BASELINE_VERSION;
        snprintf(what, sizeof what, "the PostgreSQL baseline (migrations 1..%d)", to);
    } else if (v < SL_DB_PG_BASELINE_VERSION) {
        return sl_error_set(err, SL_EFORMAT, "db",
                            "PostgreSQL schema version %d is below the baseline %d: not a "
                            "strikelab database",
                            v, SL_DB_PG_BASELINE_VERSION);
    } else {
        text = migrations[v].pg;
        to = v + 1;
        snprintf(what, sizeof what, "migration %d", to);
    }
    if (!text)
        return sl_error_set(err, SL_EINVAL, "db", "%s has no PostgreSQL text in this build",
                            what);
    if ((ret = run(db, text, err, what)) != SL_OK)
        return ret;
    if ((ret = run(db, "DELETE FROM schema_version", err, what)) != SL_OK)
        return ret;
    sl_sql_stmt *st = NULL;
    int rc = sl_sql_prepare(db->h, q_set, &st);
    if (rc == SL_SQL_OK)
        rc = sl_sql_bind_int64(st, 1, to);
    if (rc == SL_SQL_OK)
        rc = sl_sql_step(st);
    ret = rc == SL_SQL_DONE ? SL_OK : sl_db_fail(db, rc, what, err);
    sl_sql_finalize(st);
    return ret;
}

static int migrate_pg(sl_db *db, sl_error *err) {
    for (;;) {
        int rc = sl_sql_begin_write(db->h);
        if (rc != SL_SQL_OK)
            return sl_db_fail(db, rc, "starting a migration", err);
        int done = 0, ret = migrate_pg_step(db, &done, err);
        if (ret == SL_OK && (rc = sl_sql_commit(db->h)) != SL_SQL_OK)
            ret = sl_db_fail(db, rc, "committing a migration", err);
        if (ret != SL_OK) {
            sl_sql_rollback(db->h);
            return ret;
        }
        if (done)
            return SL_OK;
    }
}

int sl_db_migrate(sl_db *db, sl_error *err) {
    int ret = check_table(err);
    if (ret != SL_OK)
        return ret;
    if (sl_sql_engine(db->h) == SL_SQL_POSTGRES)
        return migrate_pg(db, err);
    return migrate_sqlite(db, err);
}
