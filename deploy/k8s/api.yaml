apiVersion: apps/v1
kind: Deployment
metadata:
  name: rotorphase-api
  labels:
    app.kubernetes.io/name: rotorphase
    app.kubernetes.io/component: api
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: rotorphase
      app.kubernetes.io/component: api
  template:
    metadata:
      labels:
        app.kubernetes.io/name: rotorphase
        app.kubernetes.io/component: api
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      terminationGracePeriodSeconds: 30
      containers:
        - name: api
          image: rotorphase
          args:
            - serve
            - --role
            - api
            - --addr
            - 0.0.0.0:8080
            - --database
            - $(DATABASE_URL)
            - --solutions-url
            - $(SOLUTIONS_URL)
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
          # measured: 163 MiB peak for a hexa solution at the default grids built and optimised
          # in one process (docs/operations.md); evaluations of cached solutions add little
          resources:
            requests:
              cpu: 500m
              memory: 256Mi
            limits:
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
---
apiVersion: v1
kind: Service
metadata:
  name: rotorphase
  labels:
    app.kubernetes.io/name: rotorphase
    app.kubernetes.io/component: api
spec:
  selector:
    app.kubernetes.io/name: rotorphase
    app.kubernetes.io/component: api
  ports:
    - name: http
      port: 80
      targetPort: http
