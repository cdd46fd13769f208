# Coordinator (P-DCoord): allocation and synchronized dual-arm motion planning. Stateless; CPU-bound planning.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: coordinator
  labels:
    app.kubernetes.io/name: coordinator
spec:
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: coordinator
  template:
    metadata:
      annotations:
        prometheus.io/scrape: "true"   # Prometheus /metrics (deploy/prometheus/README.md)
        prometheus.io/port: "9451"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: coordinator
    spec:
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: coordinator
          image: exs2d
          args: ["coordinator"]
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9451
          env:
            - name: EXS2D_COORDINATOR_SERVER_METRICS_PORT
              value: "9451"
            - name: EXS2D_CONFIG_DIR
              value: /etc/exs2d/config
            - name: EXS2D_COORDINATOR_SERVER_HOST
              value: 0.0.0.0
            - name: EXS2D_COORDINATOR_SERVER_PORT
              value: "50051"
            - name: EXS2D_COORDINATOR_SERVER_MAX_CONNECTION_AGE_S
              value: "300"
            - name: EXS2D_COORDINATOR_SERVER_MAX_CONNECTION_AGE_GRACE_S
              value: "60"
            # The same cell file as the arm gateway's (arm bases, URDF, obstacles).
            - name: EXS2D_COORDINATOR_CELL
              value: /etc/exs2d/cells/sim_default.yaml
          resources:
            requests:
              cpu: 500m
              memory: 256Mi
            limits:
              memory: 1Gi
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: config
              mountPath: /etc/exs2d/config
              readOnly: true
            - name: cells
              mountPath: /etc/exs2d/cells
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: config
          configMap:
            name: exs2d-config
        - name: cells
          configMap:
            name: exs2d-cells
        - name: tmp
          emptyDir: {}
---
apiVersion: v1
kind: Service
metadata:
  name: coordinator
  labels:
    app.kubernetes.io/name: coordinator
spec:
  selector:
    app.kubernetes.io/name: coordinator
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: grpc
