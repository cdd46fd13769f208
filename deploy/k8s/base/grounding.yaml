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
            - name: EXS2D_CONFIG_DIR
              value: /etc/exs2d/config
            - name: EXS2D_GROUNDING_SERVER_HOST
              value: 0.0.0.0
            - name: EXS2D_GROUNDING_SERVER_PORT
              value: "50052"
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
          startupProbe:
            grpc:
              port: 50052
            periodSeconds: 5
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50052
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50052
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
