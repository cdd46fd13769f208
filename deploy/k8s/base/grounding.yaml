# Grounding (SA-Map): stateless, scaled out. A headless Service (clusterIP: None) makes the name resolve to
# every ready pod, and the orchestrator's dns:///grounding:50052 channel round-robins over all of them
# (a ClusterIP Service would pin each HTTP/2 connection to one pod). Servers age their connections
# (max_connection_age) so clients re-resolve and start using pods the autoscaler adds.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: grounding
  labels:
    app.kubernetes.io/name: grounding
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: grounding
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      annotations:
        prometheus.io/scrape: "true"   # Prometheus /metrics (deploy/prometheus/README.md)
        prometheus.io/port: "9452"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: grounding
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
        - name: grounding
          image: exs2d
          args: ["grounding"]
          ports:
            - name: grpc
              containerPort: 50052
            - name: metrics
              containerPort: 9452
          env:
            - name: EXS2D_GROUNDING_SERVER_METRICS_PORT
              value: "9452"
            # /metrics (and the orchestrator's console) only with the metrics token (exs2d-tokens/metrics-token;
            # the monitoring Prometheus presents it, deploy/k8s/monitoring).
            - name: EXS2D_GROUNDING_SERVER_METRICS_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/metrics-token
            # ... over HTTPS with this service's own certificate (the gRPC port's, below).
            - name: EXS2D_GROUNDING_SERVER_METRICS_TLS
              value: "true"
            - name: EXS2D_CONFIG_DIR
              value: /etc/exs2d/config
            - name: EXS2D_GROUNDING_SERVER_HOST
              value: 0.0.0.0
            - name: EXS2D_GROUNDING_SERVER_PORT
              value: "50052"
            # Mutual TLS (Certificate exs2d-grounding-tls, tls.yaml): client certificates from the exs2d CA
            # required; the orchestrator's token (exs2d-tokens/internal-token) on every RPC but health.
            - name: EXS2D_GROUNDING_SERVER_TLS_CERT_FILE
              value: /etc/exs2d/tls/tls.crt
            - name: EXS2D_GROUNDING_SERVER_TLS_KEY_FILE
              value: /etc/exs2d/tls/tls.key
            - name: EXS2D_GROUNDING_SERVER_TLS_CLIENT_CA_FILE
              value: /etc/exs2d/tls/ca.crt
            - name: EXS2D_GROUNDING_SERVER_TLS_REQUIRE_CLIENT_CERT
              value: "true"
            # Only the orchestrator's client certificate (tls.yaml: CN orchestrator-client) may call.
            - name: EXS2D_GROUNDING_SERVER_TLS_ALLOWED_CLIENT_NAMES
              value: orchestrator-client
            - name: EXS2D_GROUNDING_SERVER_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/internal-token
            - name: EXS2D_GROUNDING_SERVER_MAX_CONNECTION_AGE_S
              value: "60"
            - name: EXS2D_GROUNDING_SERVER_MAX_CONNECTION_AGE_GRACE_S
              value: "30"
          # The HPA scales on CPU utilization relative to this request.
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 2Gi
          # Model backends load weights before turning SERVING: allow up to 5 minutes.
          # Kubernetes' native gRPC probes speak plaintext only: the probe runs in the container, over mutual
          # TLS with this pod's own certificate (it has client auth too). Health needs no token.
          startupProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50052, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 5
            failureThreshold: 60
            timeoutSeconds: 5
          readinessProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50052, --timeout_s=3,
                        --tls_ca=/etc/exs2d/tls/ca.crt, --tls_cert=/etc/exs2d/tls/tls.crt,
                        --tls_key=/etc/exs2d/tls/tls.key, --tls_server_name=localhost]
            periodSeconds: 5
            failureThreshold: 2
            timeoutSeconds: 5
          livenessProbe:
            exec:
              command: [exs2d_health_probe, --addr=127.0.0.1:50052, --timeout_s=3,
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
        - name: tls
          secret:
            secretName: exs2d-grounding-tls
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
  name: grounding
  labels:
    app.kubernetes.io/name: grounding
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: grounding
  ports:
    - name: grpc
      port: 50052
      targetPort: grpc
      appProtocol: grpc
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: grounding
  labels:
    app.kubernetes.io/name: grounding
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: grounding
  minReplicas: 2
  maxReplicas: 8
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
