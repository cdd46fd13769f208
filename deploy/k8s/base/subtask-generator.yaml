# Subtask generator (VL-SubGen): rules backend by default. The vlm backend reads its API key from the
# environment variable its config names (vlm.api_key_env: EXS2D_VLM_API_KEY), filled from the exs2d-vlm Secret.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: subtask-generator
  labels:
    app.kubernetes.io/name: subtask-generator
spec:
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: subtask-generator
  template:
    metadata:
      annotations:
        prometheus.io/scrape: "true"   # Prometheus /metrics (deploy/prometheus/README.md)
        prometheus.io/port: "9453"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: subtask-generator
    spec:
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: subtask-generator
          image: exs2d
          args: ["subtask_generator"]
          ports:
            - name: grpc
              containerPort: 50053
            - name: metrics
              containerPort: 9453
          env:
            - name: EXS2D_SUBTASK_GENERATOR_SERVER_METRICS_PORT
              value: "9453"
            - name: EXS2D_CONFIG_DIR
              value: /etc/exs2d/config
            - name: EXS2D_SUBTASK_GENERATOR_SERVER_HOST
              value: 0.0.0.0
            - name: EXS2D_SUBTASK_GENERATOR_SERVER_PORT
              value: "50053"
            - name: EXS2D_SUBTASK_GENERATOR_SERVER_MAX_CONNECTION_AGE_S
              value: "300"
            - name: EXS2D_SUBTASK_GENERATOR_SERVER_MAX_CONNECTION_AGE_GRACE_S
              value: "120"
            - name: EXS2D_VLM_API_KEY
              valueFrom:
                secretKeyRef:
                  name: exs2d-vlm
                  key: api-key
          resources:
            requests:
              cpu: 100m
              memory: 128Mi
            limits:
              memory: 512Mi
          startupProbe:
            grpc:
              port: 50053
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50053
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50053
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
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: config
          configMap:
            name: exs2d-config
        - name: tmp
          emptyDir: {}
---
apiVersion: v1
kind: Service
metadata:
  name: subtask-generator
  labels:
    app.kubernetes.io/name: subtask-generator
spec:
  selector:
    app.kubernetes.io/name: subtask-generator
  ports:
    - name: grpc
      port: 50053
      targetPort: grpc
      appProtocol: grpc
