-- Portable SQL (SQLite and PostgreSQL): solution metadata, jobs, their trials and results.
-- Times are Unix milliseconds; JSON documents are TEXT; `seq` orders rows by creation.

CREATE TABLE solutions (
    id TEXT PRIMARY KEY,
    seq BIGINT NOT NULL UNIQUE,
    case_name TEXT NOT NULL,
    request TEXT NOT NULL,
    status TEXT NOT NULL,
    summary TEXT,
    error TEXT,
    created_at BIGINT NOT NULL,
    updated_at BIGINT NOT NULL
);

CREATE TABLE jobs (
    id TEXT PRIMARY KEY,
    seq BIGINT NOT NULL UNIQUE,
    idempotency_key TEXT UNIQUE,
    request_hash TEXT NOT NULL,
    request TEXT NOT NULL,
    solution_id TEXT NOT NULL,
    state TEXT NOT NULL,
    cancel_requested BIGINT NOT NULL,
    evaluations BIGINT NOT NULL,
    budget BIGINT NOT NULL,
    best_value_db DOUBLE PRECISION,
    best_phases_deg TEXT,
    result TEXT,
    error TEXT,
    attempts BIGINT NOT NULL,
    version BIGINT NOT NULL,
    created_at BIGINT NOT NULL,
    updated_at BIGINT NOT NULL
);

CREATE INDEX jobs_state_seq ON jobs (state, seq);

CREATE TABLE trials (
    job_id TEXT NOT NULL,
    evaluation BIGINT NOT NULL,
    iteration BIGINT NOT NULL,
    point TEXT NOT NULL,
    phases_deg TEXT NOT NULL,
    value_db DOUBLE PRECISION,
    error TEXT,
    PRIMARY KEY (job_id, evaluation)
);
