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
        fsGroup: 10001   # the mounted Secrets (mode 0440) are group-readable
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
            # /metrics (and the orchestrator's console) only with the metrics token (exs2d-tokens/metrics-token;
            # the monitoring Prometheus presents it, deploy/k8s/monitoring).
            - name: EXS2D_COORDINATOR_SERVER_METRICS_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/metrics-token
            # ... over HTTPS with this service's own certificate (the gRPC port's, below).
            - name: EXS2D_COORDINATOR_SERVER_METRICS_TLS
              value: "true"
            - name: EXS2D_CONFIG_DIR
              value: /etc/exs2d/config
            - name: EXS2D_COORDINATOR_SERVER_HOST
              value: 0.0.0.0
            - name: EXS2D_COORDINATOR_SERVER_PORT
              value: "50051"
            # Mutual TLS (Certificate exs2d-coordinator-tls, tls.yaml): client certificates from the exs2d CA
            # required; the orchestrator's token (exs2d-tokens/internal-token) on every RPC but health.
            - name: EXS2D_COORDINATOR_SERVER_TLS_CERT_FILE
              value: /etc/exs2d/tls/tls.crt
            - name: EXS2D_COORDINATOR_SERVER_TLS_KEY_FILE
              value: /etc/exs2d/tls/tls.key
            - name: EXS2D_COORDINATOR_SERVER_TLS_CLIENT_CA_FILE
              value: /etc/exs2d/tls/ca.crt
            - name: EXS2D_COORDINATOR_SERVER_TLS_REQUIRE_CLIENT_CERT
              value: "true"
            # Only the orchestrator's client certificate (tls.yaml: CN orchestrator-client) may call.
            - name: EXS2D_COORDINATOR_SERVER_TLS_ALLOWED_CLIENT_NAMES
              value: orchestrator-client
            - name: EXS2D_COORDINATOR_SERVER_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/internal-token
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
          # Kubernetes' native gRPC probes speak plaintext only: the probe runs in the container, over mutual
          # TLS with this pod's own certificate (it has client auth too). Health needs no token.
          startupProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50051, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 2
            failureThreshold: 60
            timeoutSeconds: 5
          readinessProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50051, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 5
            failureThreshold: 2
            timeoutSeconds: 5
          livenessProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50051, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 10
            failureThreshold: 3
            timeoutSeconds: 5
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
            - name: tls
              mountPath: /etc/exs2d/tls
              readOnly: true
            - name: tokens
              mountPath: /etc/exs2d/secrets/tokens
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
        - name: tls
          secret:
            secretName: exs2d-coordinator-tls
            defaultMode: 0440
        # Only the keys this pod needs (deploy/k8s/base/kustomization.yaml, exs2d-tokens).
        - name: tokens
          secret:
            secretName: exs2d-tokens
            defaultMode: 0440
            items:
              - key: internal-token
                path: internal-token
              - key: metrics-token
                path: metrics-token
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
