-- Studies: a list or product of job requests fanned out into one job per point. `points` holds
-- each point's own fields (JSON array of objects), `job_ids` the job of each point, in order.

CREATE TABLE studies (
    id TEXT PRIMARY KEY,
    seq BIGINT NOT NULL UNIQUE,
    name TEXT NOT NULL,
    request TEXT NOT NULL,
    points TEXT NOT NULL,
    job_ids TEXT NOT NULL,
    created_at BIGINT NOT NULL
);
