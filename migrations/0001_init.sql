-- 0001_init.sql: the first schema of the swashgap store.
-- Times are integer milliseconds since the Unix epoch. Arrays are
-- little-endian float32 BLOBs whose length is checked against their shape.

CREATE TABLE tokens (
    id TEXT PRIMARY KEY,
    hash BLOB NOT NULL CHECK (length(hash) = 32),
    role TEXT NOT NULL CHECK (role IN ('read', 'submit', 'admin', 'worker')),
    name TEXT NOT NULL DEFAULT '',
    created_ms INTEGER NOT NULL,
    revoked_ms INTEGER
) STRICT;

CREATE TABLE designs (
    seq INTEGER PRIMARY KEY,
    id TEXT NOT NULL UNIQUE,
    revision INTEGER NOT NULL CHECK (revision >= 1),  -- the latest
    created_ms INTEGER NOT NULL,
    updated_ms INTEGER NOT NULL,
    deleted_ms INTEGER
) STRICT;

CREATE TABLE design_revisions (
    design_id TEXT NOT NULL REFERENCES designs (id),
    revision INTEGER NOT NULL CHECK (revision >= 1),
    name TEXT NOT NULL,
    description TEXT NOT NULL DEFAULT '',
    machine TEXT NOT NULL CHECK (json_valid(machine)),
    created_ms INTEGER NOT NULL,
    PRIMARY KEY (design_id, revision)
) STRICT;

-- A revision, once written, is what the jobs that name it ran on.
CREATE TRIGGER design_revisions_immutable_u BEFORE UPDATE ON design_revisions
BEGIN
    SELECT RAISE(ABORT, 'design revisions are immutable');
END;
CREATE TRIGGER design_revisions_immutable_d BEFORE DELETE ON design_revisions
BEGIN
    SELECT RAISE(ABORT, 'design revisions are immutable');
END;

CREATE TABLE jobs (
    seq INTEGER PRIMARY KEY,
    id TEXT NOT NULL UNIQUE,
    state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'cancelling',
                                         'succeeded', 'failed', 'cancelled')),
    version INTEGER NOT NULL DEFAULT 1,
    name TEXT NOT NULL DEFAULT '',
    analysis TEXT NOT NULL DEFAULT '',
    case_json TEXT NOT NULL,
    design_id TEXT,
    design_revision INTEGER,
    owner TEXT NOT NULL,
    idem_key TEXT,
    body_hash BLOB,
    attempt INTEGER NOT NULL DEFAULT 0 CHECK (attempt >= 0),
    max_attempts INTEGER NOT NULL CHECK (max_attempts >= 1),
    worker TEXT,
    lease TEXT,
    lease_until_ms INTEGER,
    progress_fraction REAL,
    progress_stage TEXT,
    progress_revolution INTEGER,
    progress_angle_deg REAL,
    progress_ms INTEGER,
    created_ms INTEGER NOT NULL,
    started_ms INTEGER,
    finished_ms INTEGER,
    error_code TEXT,
    error_message TEXT,
    FOREIGN KEY (design_id, design_revision)
        REFERENCES design_revisions (design_id, revision),
    -- a lease exists exactly while a worker holds the job
    CHECK ((state IN ('running', 'cancelling')) =
           (lease IS NOT NULL AND lease_until_ms IS NOT NULL))
) STRICT;

CREATE INDEX jobs_by_state ON jobs (state, seq);
CREATE INDEX jobs_by_lease ON jobs (lease_until_ms)
    WHERE lease_until_ms IS NOT NULL;
CREATE INDEX jobs_by_design ON jobs (design_id, seq)
    WHERE design_id IS NOT NULL;
CREATE UNIQUE INDEX jobs_by_idem_key ON jobs (owner, idem_key)
    WHERE idem_key IS NOT NULL;

-- One result per job, written with the job's move to 'succeeded'.
CREATE TABLE results (
    job_id TEXT PRIMARY KEY REFERENCES jobs (id),
    summary TEXT NOT NULL CHECK (json_valid(summary)),
    created_ms INTEGER NOT NULL
) STRICT;

CREATE TABLE series (
    job_id TEXT NOT NULL REFERENCES results (job_id),
    ord INTEGER NOT NULL,
    name TEXT NOT NULL,
    unit TEXT NOT NULL DEFAULT '',
    n INTEGER NOT NULL CHECK (n >= 1),
    data BLOB NOT NULL CHECK (length(data) = 4 * n),
    UNIQUE (job_id, ord),
    UNIQUE (job_id, name)
) STRICT;

CREATE TABLE fields (
    job_id TEXT NOT NULL REFERENCES results (job_id),
    ord INTEGER NOT NULL,
    gap TEXT NOT NULL,
    quantity TEXT NOT NULL,
    unit TEXT NOT NULL DEFAULT '',
    angle_deg REAL NOT NULL,
    nj INTEGER NOT NULL CHECK (nj >= 1),
    ni INTEGER NOT NULL CHECK (ni >= 1),
    data BLOB NOT NULL CHECK (length(data) = 4 * nj * ni),
    UNIQUE (job_id, ord),
    UNIQUE (job_id, gap, quantity, angle_deg)
) STRICT;
