# Settings shared by the API and the workers (flags of `rotorphase serve`).
apiVersion: v1
kind: ConfigMap
metadata:
  name: rotorphase
data:
  ROTORPHASE_LOG: info
  LEASE_S: "30"
  HEARTBEAT_S: "5"
  JOB_WORKERS: "1"
  # solution payloads, shared by every pod: one object per solution, written once
  SOLUTIONS_URL: s3://rotorphase/solutions
  AWS_REGION: us-east-1
  # an S3-compatible store in the cluster (MinIO, Ceph RGW) instead of AWS: its URL, and
  # AWS_ALLOW_HTTP: "true" when it is plain HTTP
  # AWS_ENDPOINT: http://minio.storage.svc:9000
