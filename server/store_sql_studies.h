/*
 * store_sql_studies.h: the SQL of studies (store_studies.c), for
 * store_int.h's statement table. Included by store_int.h only.
 */
#ifndef SWASHGAP_STORE_SQL_STUDIES_H
#define SWASHGAP_STORE_SQL_STUDIES_H

#define STUDY_COLS                                                             \
    "id, seq, name, owner, mode, n_points, design_id, design_revision, "       \
    "axes_json, version, created_ms, cancelled_ms"
#define STUDY_NCOLS 12

/* A point is cancelled as a job is (S_JOB_CANCEL). */
#define STUDY_STMTS(X)                                                         \
    X(S_STUDY_BY_KEY, "SELECT id, body_hash FROM studies "                     \
                      "WHERE owner = ?1 AND idem_key = ?2")                    \
    X(S_STUDY_INSERT,                                                          \
      "INSERT INTO studies (id, name, owner, mode, base_json, axes_json, "     \
      "n_points, design_id, design_revision, idem_key, body_hash, "            \
      "created_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, "     \
      "?12)")                                                                  \
    X(S_STUDY_JOB_INSERT,                                                      \
      "INSERT INTO jobs (id, state, name, analysis, case_json, design_id, "    \
      "design_revision, owner, max_attempts, created_ms, study_id, "           \
      "study_point) VALUES (?1, 'queued', coalesce(json_extract(?2, "          \
      "'$.name'), ''), coalesce(json_extract(?2, '$.analysis'), ''), ?2, ?3, " \
      "?4, ?5, ?6, ?7, ?8, ?9)")                                               \
    X(S_STUDY_GET, "SELECT " STUDY_COLS " FROM studies WHERE id = ?1")         \
    X(S_STUDY_GET_BASE,                                                        \
      "SELECT " STUDY_COLS ", base_json FROM studies WHERE id = ?1")           \
    X(S_STUDY_COUNTS,                                                          \
      "SELECT state, count(*), sum(version), total(progress_fraction), "       \
      "max(finished_ms) FROM jobs WHERE study_id = ?1 GROUP BY state")         \
    X(S_STUDY_LIST, "SELECT " STUDY_COLS " FROM studies WHERE seq < ?1 "       \
                    "AND (?2 IS NULL OR owner = ?2) "                          \
                    "AND (?3 IS NULL OR design_id = ?3) "                      \
                    "ORDER BY seq DESC LIMIT ?4")                              \
    X(S_STUDY_CANCEL_JOBS,                                                     \
      "UPDATE jobs SET state = CASE state WHEN 'queued' THEN 'cancelled' "     \
      "ELSE 'cancelling' END, finished_ms = CASE state WHEN 'queued' THEN "    \
      "?2 ELSE NULL END, version = version + 1 "                               \
      "WHERE study_id = ?1 AND state IN ('queued', 'running') "                \
      "RETURNING state")                                                       \
    X(S_STUDY_MARK_CANCELLED,                                                  \
      "UPDATE studies SET version = version + (cancelled_ms IS NULL), "        \
      "cancelled_ms = coalesce(cancelled_ms, ?2) WHERE id = ?1")               \
    X(S_STUDY_POINTS,                                                          \
      "SELECT j.study_point, j.id, j.state, coalesce(j.error_code, ''), "      \
      "coalesce(j.error_message, ''), r.summary FROM jobs j LEFT JOIN "        \
      "results r ON r.job_id = j.id WHERE j.study_id = ?1 "                    \
      "ORDER BY j.study_point")

#endif
