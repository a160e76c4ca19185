-- Leases: the worker holding a running job (`lease_owner`) and until when (`lease_expires_at`, Unix
-- ms); a job whose lease has expired is claimed again by another worker. `attempts` is the fencing
-- token: every write of a worker names the attempt it claimed. `confirm_progress` is the running
-- full confirm's progress (JSON), written with the heartbeat so that every process can show it.

ALTER TABLE jobs ADD COLUMN lease_owner TEXT;
ALTER TABLE jobs ADD COLUMN lease_expires_at BIGINT;
ALTER TABLE jobs ADD COLUMN confirm_progress TEXT;
