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
            - name: EXS2D_CONFIG_DIR
              value: /etc/exs2d/config
            - name: EXS2D_ARM_GATEWAY_SERVER_HOST
              value: 0.0.0.0
            - name: EXS2D_ARM_GATEWAY_SERVER_PORT
              value: "50054"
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
          startupProbe:
            grpc:
              port: 50054
            periodSeconds: 2
            failureThreshold: 90
          readinessProbe:
            grpc:
              port: 50054
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50054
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
