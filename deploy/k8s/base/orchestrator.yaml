# Orchestrator: the public ExecuteTask API. One replica: it owns the cell and the SQLite task store on a
# ReadWriteOnce volume, so updates are Recreate (two writers must never share the database file).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: orchestrator-store
  labels:
    app.kubernetes.io/name: orchestrator
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: orchestrator
  labels:
    app.kubernetes.io/name: orchestrator
spec:
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: orchestrator
  template:
    metadata:
      annotations:
        prometheus.io/scrape: "true"   # Prometheus /metrics (deploy/prometheus/README.md)
        prometheus.io/port: "9450"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: orchestrator
    spec:
      # shutdown_grace_s (10) for in-flight calls, plus the time to stop the cell and close the store.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: orchestrator
          image: exs2d
          args: ["orchestrator"]
          ports:
            - name: grpc
              containerPort: 50050
            - name: metrics
              containerPort: 9450
          env:
            - name: EXS2D_ORCHESTRATOR_SERVER_METRICS_PORT
              value: "9450"
            # /metrics (and the orchestrator's console) only with the metrics token (exs2d-tokens/metrics-token;
            # the monitoring Prometheus presents it, deploy/k8s/monitoring).
            - name: EXS2D_ORCHESTRATOR_SERVER_METRICS_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/metrics-token
            # ... over HTTPS with this service's own certificate (the gRPC port's, below).
            - name: EXS2D_ORCHESTRATOR_SERVER_METRICS_TLS
              value: "true"
            - name: EXS2D_CONFIG_DIR
              value: /etc/exs2d/config
            - name: EXS2D_ORCHESTRATOR_SERVER_HOST
              value: 0.0.0.0
            - name: EXS2D_ORCHESTRATOR_SERVER_PORT
              value: "50050"
            # The public API: TLS; client certificates verified when presented, not required (outside
            # clients authenticate with a token from exs2d-tokens/api-tokens, docs/deployment.md "Security").
            - name: EXS2D_ORCHESTRATOR_SERVER_TLS_CERT_FILE
              value: /etc/exs2d/tls/tls.crt
            - name: EXS2D_ORCHESTRATOR_SERVER_TLS_KEY_FILE
              value: /etc/exs2d/tls/tls.key
            - name: EXS2D_ORCHESTRATOR_SERVER_TLS_CLIENT_CA_FILE
              value: /etc/exs2d/tls/ca.crt
            - name: EXS2D_ORCHESTRATOR_SERVER_TLS_REQUIRE_CLIENT_CERT
              value: "false"
            - name: EXS2D_ORCHESTRATOR_SERVER_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/api-tokens
            # ExecuteTask streams last as long as a task (loop.default_deadline_s, 900 s): age connections
            # slowly and give streams the whole task length to finish (clients resume with WatchTask anyway).
            - name: EXS2D_ORCHESTRATOR_SERVER_MAX_CONNECTION_AGE_S
              value: "1800"
            - name: EXS2D_ORCHESTRATOR_SERVER_MAX_CONNECTION_AGE_GRACE_S
              value: "900"
            - name: EXS2D_ORCHESTRATOR_STORE_PATH
              value: /data/tasks.db
            - name: EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TARGET
              value: dns:///arm-gateway:50054
            # The headless grounding Service resolves to every ready pod: round-robin over all of them.
            - name: EXS2D_ORCHESTRATOR_GROUNDING_TARGET
              value: dns:///grounding:50052
            - name: EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TARGET
              value: dns:///subtask-generator:50053
            - name: EXS2D_ORCHESTRATOR_COORDINATOR_TARGET
              value: dns:///coordinator:50051
            # Outbound: mutual TLS to each inner service with the client certificate exs2d-orchestrator-client-tls
            # and the inner services' token.
            - name: EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TLS_ENABLED
              value: "true"
            - name: EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TLS_CA_FILE
              value: /etc/exs2d/tls-client/ca.crt
            - name: EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TLS_CERT_FILE
              value: /etc/exs2d/tls-client/tls.crt
            - name: EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TLS_KEY_FILE
              value: /etc/exs2d/tls-client/tls.key
            - name: EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/internal-token
            - name: EXS2D_ORCHESTRATOR_GROUNDING_TLS_ENABLED
              value: "true"
            - name: EXS2D_ORCHESTRATOR_GROUNDING_TLS_CA_FILE
              value: /etc/exs2d/tls-client/ca.crt
            - name: EXS2D_ORCHESTRATOR_GROUNDING_TLS_CERT_FILE
              value: /etc/exs2d/tls-client/tls.crt
            - name: EXS2D_ORCHESTRATOR_GROUNDING_TLS_KEY_FILE
              value: /etc/exs2d/tls-client/tls.key
            - name: EXS2D_ORCHESTRATOR_GROUNDING_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/internal-token
            - name: EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TLS_ENABLED
              value: "true"
            - name: EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TLS_CA_FILE
              value: /etc/exs2d/tls-client/ca.crt
            - name: EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TLS_CERT_FILE
              value: /etc/exs2d/tls-client/tls.crt
            - name: EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TLS_KEY_FILE
              value: /etc/exs2d/tls-client/tls.key
            - name: EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/internal-token
            - name: EXS2D_ORCHESTRATOR_COORDINATOR_TLS_ENABLED
              value: "true"
            - name: EXS2D_ORCHESTRATOR_COORDINATOR_TLS_CA_FILE
              value: /etc/exs2d/tls-client/ca.crt
            - name: EXS2D_ORCHESTRATOR_COORDINATOR_TLS_CERT_FILE
              value: /etc/exs2d/tls-client/tls.crt
            - name: EXS2D_ORCHESTRATOR_COORDINATOR_TLS_KEY_FILE
              value: /etc/exs2d/tls-client/tls.key
            - name: EXS2D_ORCHESTRATOR_COORDINATOR_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/internal-token
          resources:
            requests:
              cpu: 250m
              memory: 256Mi
            limits:
              memory: 1Gi
          # Kubernetes' native gRPC probes speak plaintext only: the probe runs in the container, over mutual
          # TLS with this pod's own certificate (it has client auth too). Health needs no token.
          startupProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50050, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 2
            failureThreshold: 60
            timeoutSeconds: 5
          readinessProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50050, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 5
            failureThreshold: 2
            timeoutSeconds: 5
          livenessProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50050, --timeout_s=3,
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
            - name: store
              mountPath: /data
            - name: tls
              mountPath: /etc/exs2d/tls
              readOnly: true
            - name: tls-client
              mountPath: /etc/exs2d/tls-client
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
        - name: store
          persistentVolumeClaim:
            claimName: orchestrator-store
        - name: tls
          secret:
            secretName: exs2d-orchestrator-tls
            defaultMode: 0440
        - name: tls-client
          secret:
            secretName: exs2d-orchestrator-client-tls
            defaultMode: 0440
        # Only the keys this pod needs (deploy/k8s/base/kustomization.yaml, exs2d-tokens).
        - name: tokens
          secret:
            secretName: exs2d-tokens
            defaultMode: 0440
            items:
              - key: api-tokens
                path: api-tokens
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
  name: orchestrator
  labels:
    app.kubernetes.io/name: orchestrator
spec:
  selector:
    app.kubernetes.io/name: orchestrator
  ports:
    - name: grpc
      port: 50050
      targetPort: grpc
      appProtocol: grpc
