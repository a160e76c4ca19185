apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: rotorphase-api
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: rotorphase
      app.kubernetes.io/component: api
---
# a drained worker releases its job at once; keep one running through voluntary disruptions
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: rotorphase-worker
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: rotorphase
      app.kubernetes.io/component: worker
