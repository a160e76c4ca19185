# Replace both values before applying (or manage this Secret outside the kustomization): the
# bearer token of the mutating routes (at least 16 characters) and the PostgreSQL URL.
apiVersion: v1
kind: Secret
metadata:
  name: rotorphase
type: Opaque
stringData:
  ROTORPHASE_TOKEN: replace-with-a-long-random-token
  DATABASE_URL: postgres://rotorphase:replace-me@postgres.example.internal:5432/rotorphase
