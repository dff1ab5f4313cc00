-- 0002_admission.sql: what admission control, retention and the per-job
-- time limit need.
-- kept: a finished job that the retention never purges (POST
--   /v1/jobs/{id}:keep).
-- claimed_ms: when the current attempt was claimed, for the wall-clock
--   limit of one attempt (NULL while no worker holds the job).
ALTER TABLE jobs ADD COLUMN kept INTEGER NOT NULL DEFAULT 0
    CHECK (kept IN (0, 1));
ALTER TABLE jobs ADD COLUMN claimed_ms INTEGER;

-- the retention's scan: finished jobs by age
CREATE INDEX jobs_by_finish ON jobs (finished_ms)
    WHERE finished_ms IS NOT NULL AND kept = 0;
