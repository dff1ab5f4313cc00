-- 0003_studies.sql: studies (sweeps and maps whose points are jobs),
-- ownership of designs, token expiry, and the lanes of fair claiming.
--
-- A study stores its canonical base case and its axes; its points are
-- ordinary jobs that name it (study_id, study_point), so workers, leases,
-- retries and cancel treat them like any job.
CREATE TABLE studies (
    seq INTEGER PRIMARY KEY,
    id TEXT NOT NULL UNIQUE,
    name TEXT NOT NULL,
    owner TEXT NOT NULL,
    mode TEXT NOT NULL CHECK (mode IN ('grid', 'list')),
    base_json TEXT NOT NULL CHECK (json_valid(base_json)),
    axes_json TEXT NOT NULL CHECK (json_valid(axes_json)),
    n_points INTEGER NOT NULL CHECK (n_points >= 1),
    design_id TEXT,
    design_revision INTEGER,
    idem_key TEXT,
    body_hash BLOB,
    version INTEGER NOT NULL DEFAULT 1,
    created_ms INTEGER NOT NULL,
    cancelled_ms INTEGER,
    FOREIGN KEY (design_id, design_revision)
        REFERENCES design_revisions (design_id, revision)
) STRICT;

CREATE INDEX studies_by_owner ON studies (owner, seq);
CREATE INDEX studies_by_design ON studies (design_id, seq)
    WHERE design_id IS NOT NULL;
CREATE UNIQUE INDEX studies_by_idem_key ON studies (owner, idem_key)
    WHERE idem_key IS NOT NULL;

ALTER TABLE jobs ADD COLUMN study_id TEXT REFERENCES studies (id);
ALTER TABLE jobs ADD COLUMN study_point INTEGER;
CREATE INDEX jobs_by_study ON jobs (study_id, study_point)
    WHERE study_id IS NOT NULL;
CREATE INDEX jobs_by_owner ON jobs (owner, seq);

-- A study goes with the last of its points (the retention purges jobs).
CREATE TRIGGER studies_purge AFTER DELETE ON jobs
WHEN old.study_id IS NOT NULL AND NOT EXISTS
    (SELECT 1 FROM jobs WHERE study_id = old.study_id)
BEGIN
    DELETE FROM studies WHERE id = old.study_id;
END;

-- Who made a design (designs made before this migration: nobody, so
-- only an admin may delete them when tokens are required).
ALTER TABLE designs ADD COLUMN owner TEXT NOT NULL DEFAULT '';

-- A token may expire; NULL: never.
ALTER TABLE tokens ADD COLUMN expires_ms INTEGER;

-- Fair claiming. A job's lane is its study, or for a single job its
-- owner's single jobs. lanes holds exactly the lanes with queued jobs and
-- when each was last served (a claim number); a claim serves the lane
-- served longest ago (a new lane first), and in it the oldest job. The
-- triggers keep lanes exact whatever moves a job into or out of the
-- queue (submission, claim, cancel, a lease that ran out, a hand-back).
ALTER TABLE jobs ADD COLUMN lane TEXT
    GENERATED ALWAYS AS (coalesce(study_id, 'o:' || owner)) VIRTUAL;
CREATE INDEX jobs_queued_by_lane ON jobs (lane, seq) WHERE state = 'queued';

CREATE TABLE lanes (
    lane TEXT PRIMARY KEY,
    served INTEGER NOT NULL DEFAULT 0
) STRICT;
CREATE INDEX lanes_by_served ON lanes (served);
INSERT INTO lanes (lane) SELECT DISTINCT lane FROM jobs WHERE state = 'queued';

CREATE TRIGGER lanes_enter_insert AFTER INSERT ON jobs
WHEN new.state = 'queued'
BEGIN
    INSERT OR IGNORE INTO lanes (lane) VALUES (new.lane);
END;

CREATE TRIGGER lanes_enter_update AFTER UPDATE OF state ON jobs
WHEN new.state = 'queued' AND old.state != 'queued'
BEGIN
    INSERT OR IGNORE INTO lanes (lane) VALUES (new.lane);
END;

CREATE TRIGGER lanes_leave AFTER UPDATE OF state ON jobs
WHEN old.state = 'queued' AND new.state != 'queued'
BEGIN
    UPDATE lanes SET served = (SELECT max(served) FROM lanes) + 1
        WHERE lane = old.lane AND new.state = 'running';
    DELETE FROM lanes WHERE lane = old.lane AND NOT EXISTS
        (SELECT 1 FROM jobs WHERE lane = old.lane AND state = 'queued');
END;
