# Headless Services for Prometheus (deploy/k8s/monitoring/prometheus.yml): one per service, exposing only its
# /metrics port, so that its DNS name has one A record per ready pod (every grounding replica included) and the
# gRPC Services keep their own shape. The base NetworkPolicy still admits only the Prometheus pods to them.
---
apiVersion: v1
kind: Service
metadata:
  name: orchestrator-metrics
  labels:
    app.kubernetes.io/name: orchestrator
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: orchestrator
  ports:
    - name: metrics
      port: 9450
      targetPort: metrics
---
apiVersion: v1
kind: Service
metadata:
  name: coordinator-metrics
  labels:
    app.kubernetes.io/name: coordinator
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: coordinator
  ports:
    - name: metrics
      port: 9451
      targetPort: metrics
---
apiVersion: v1
kind: Service
metadata:
  name: grounding-metrics
  labels:
    app.kubernetes.io/name: grounding
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: grounding
  ports:
    - name: metrics
      port: 9452
      targetPort: metrics
---
apiVersion: v1
kind: Service
metadata:
  name: subtask-generator-metrics
  labels:
    app.kubernetes.io/name: subtask-generator
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: subtask-generator
  ports:
    - name: metrics
      port: 9453
      targetPort: metrics
---
apiVersion: v1
kind: Service
metadata:
  name: arm-gateway-metrics
  labels:
    app.kubernetes.io/name: arm-gateway
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: arm-gateway
  ports:
    - name: metrics
      port: 9454
      targetPort: metrics
