# Replace the values before applying (or manage this Secret outside the kustomization): the
# bearer token of the mutating routes (at least 16 characters), the PostgreSQL URL and the
# object store's credentials (leave the AWS keys out to use the pod's IAM role instead).
apiVersion: v1
kind: Secret
metadata:
  name: rotorphase
type: Opaque
stringData:
  ROTORPHASE_TOKEN: replace-with-a-long-random-token
  DATABASE_URL: postgres://rotorphase:replace-me@postgres.example.internal:5432/rotorphase
  AWS_ACCESS_KEY_ID: replace-me
  AWS_SECRET_ACCESS_KEY: replace-me
