-- Finished refinement rounds of a job (the round's record and its simulated loads, as JSON): a job
-- resumed after a crash takes them instead of simulating them again.

CREATE TABLE job_rounds (
    job_id TEXT NOT NULL,
    round BIGINT NOT NULL,
    checkpoint TEXT NOT NULL,
    PRIMARY KEY (job_id, round)
);
