apiVersion: apps/v1
kind: Deployment
metadata:
  name: rotorphase-worker
  labels:
    app.kubernetes.io/name: rotorphase
    app.kubernetes.io/component: worker
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: rotorphase
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: rotorphase
        app.kubernetes.io/component: worker
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      # SIGTERM: the running job finishes its batch (or confirm revolution) and is released
      terminationGracePeriodSeconds: 60
      containers:
        - name: worker
          image: rotorphase
          args:
            - serve
            - --role
            - worker
            - --addr
            - 0.0.0.0:8080
            - --database
            - $(DATABASE_URL)
            - --solutions-url
            - $(SOLUTIONS_URL)
            - --lease-s
            - $(LEASE_S)
            - --heartbeat-s
            - $(HEARTBEAT_S)
            - --job-workers
            - $(JOB_WORKERS)
          envFrom:
            - configMapRef:
                name: rotorphase
            - secretRef:
                name: rotorphase
          ports:
            - name: http
              containerPort: 8080
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            failureThreshold: 3
          # a job's batches use every core it is given; measured 163 MiB peak for the hexa at the
          # default grids (docs/operations.md), more during a full confirm's wake
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
            limits:
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
