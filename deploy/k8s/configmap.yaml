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
