# Arm gateway: one cell (two arms + camera) per process, never load-balanced (docs/architecture.md §2). A single-replica
# StatefulSet gives the cell a stable identity (arm-gateway-0.arm-gateway) and at-most-one semantics during
# updates: the old pod has stopped (and stopped the arms) before the new one starts. For a second cell, add
# another overlay (namespace) with its own cell file.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: arm-gateway
  labels:
    app.kubernetes.io/name: arm-gateway
spec:
  replicas: 1
  serviceName: arm-gateway
  podManagementPolicy: OrderedReady
  selector:
    matchLabels:
      app.kubernetes.io/name: arm-gateway
  template:
    metadata:
      annotations:
        prometheus.io/scrape: "true"   # Prometheus /metrics (deploy/prometheus/README.md)
        prometheus.io/port: "9454"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: arm-gateway
    spec:
      # Long enough for a round in flight to be stopped cleanly and the arms parked.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001   # the mounted Secrets (mode 0440) are group-readable
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: arm-gateway
          image: exs2d
          args: ["arm_gateway"]
          ports:
            - name: grpc
              containerPort: 50054
            - name: metrics
              containerPort: 9454
          env:
            - name: EXS2D_ARM_GATEWAY_SERVER_METRICS_PORT
              value: "9454"
            # /metrics (and the orchestrator's console) only with the metrics token (exs2d-tokens/metrics-token;
            # the monitoring Prometheus presents it, deploy/k8s/monitoring).
            - name: EXS2D_ARM_GATEWAY_SERVER_METRICS_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/metrics-token
            # ... over HTTPS with this service's own certificate (the gRPC port's, below).
            - name: EXS2D_ARM_GATEWAY_SERVER_METRICS_TLS
              value: "true"
            - name: EXS2D_CONFIG_DIR
              value: /etc/exs2d/config
            - name: EXS2D_ARM_GATEWAY_SERVER_HOST
              value: 0.0.0.0
            - name: EXS2D_ARM_GATEWAY_SERVER_PORT
              value: "50054"
            # Mutual TLS (Certificate exs2d-arm-gateway-tls, tls.yaml): client certificates from the exs2d CA
            # required; the orchestrator's token (exs2d-tokens/internal-token) on every RPC but health.
            - name: EXS2D_ARM_GATEWAY_SERVER_TLS_CERT_FILE
              value: /etc/exs2d/tls/tls.crt
            - name: EXS2D_ARM_GATEWAY_SERVER_TLS_KEY_FILE
              value: /etc/exs2d/tls/tls.key
            - name: EXS2D_ARM_GATEWAY_SERVER_TLS_CLIENT_CA_FILE
              value: /etc/exs2d/tls/ca.crt
            - name: EXS2D_ARM_GATEWAY_SERVER_TLS_REQUIRE_CLIENT_CERT
              value: "true"
            # Only the orchestrator's client certificate (tls.yaml: CN orchestrator-client) may call.
            - name: EXS2D_ARM_GATEWAY_SERVER_TLS_ALLOWED_CLIENT_NAMES
              value: orchestrator-client
            - name: EXS2D_ARM_GATEWAY_SERVER_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/internal-token
            # ExecuteRound streams last one round (the orchestrator's loop.round_timeout_s, 120 s).
            - name: EXS2D_ARM_GATEWAY_SERVER_MAX_CONNECTION_AGE_S
              value: "600"
            - name: EXS2D_ARM_GATEWAY_SERVER_MAX_CONNECTION_AGE_GRACE_S
              value: "150"
            - name: EXS2D_ARM_GATEWAY_BACKEND
              value: sim
            - name: EXS2D_ARM_GATEWAY_CELL
              value: /etc/exs2d/cells/sim_default.yaml
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              memory: 2Gi
          # Kubernetes' native gRPC probes speak plaintext only: the probe runs in the container, over mutual
          # TLS with this pod's own certificate (it has client auth too). Health needs no token.
          startupProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50054, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 2
            failureThreshold: 90
            timeoutSeconds: 5
          readinessProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50054, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 5
            failureThreshold: 2
            timeoutSeconds: 5
          livenessProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50054, --timeout_s=3,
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
            secretName: exs2d-arm-gateway-tls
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
# Headless: the StatefulSet's governing Service; resolves to the one pod.
apiVersion: v1
kind: Service
metadata:
  name: arm-gateway
  labels:
    app.kubernetes.io/name: arm-gateway
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: arm-gateway
  ports:
    - name: grpc
      port: 50054
      targetPort: grpc
      appProtocol: grpc
