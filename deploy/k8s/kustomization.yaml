# rotorphase on Kubernetes: an API Deployment behind a Service and a worker Deployment, both on
# one PostgreSQL named by the Secret. Render: kubectl kustomize deploy/k8s
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: rotorphase
labels:
  - pairs:
      app.kubernetes.io/part-of: rotorphase
    includeSelectors: false
resources:
  - namespace.yaml
  - configmap.yaml
  - secret.yaml
  - api.yaml
  - worker.yaml
  - disruption.yaml
images:
  - name: rotorphase
    newName: rotorphase
    newTag: latest
