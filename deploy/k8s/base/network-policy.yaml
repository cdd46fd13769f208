# Ingress NetworkPolicy (needs a CNI that enforces it: Calico, Cilium, ...). Everything in the namespace is
# denied by default; then, per service:
#   - the orchestrator's gRPC port 50050 is open to every client (the public API: TLS + bearer token);
#   - each inner service's gRPC port (coordinator 50051, grounding 50052, subtask generator 50053, arm gateway
#     50054) only from the orchestrator's pods (app.kubernetes.io/name: orchestrator, same namespace);
#   - every metrics port (9450-9454: /metrics, and the orchestrator's console) only from the Prometheus
#     scraper: pods labelled app.kubernetes.io/name: prometheus in the namespace labelled
#     kubernetes.io/metadata.name: monitoring. If your Prometheus runs elsewhere, patch the `from` of the
#     metrics rules in an overlay (deploy/prometheus/README.md).
# Health probes run inside the containers (exec), so they need no rule. Egress is not restricted.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: default-deny-ingress
spec:
  podSelector: {}
  policyTypes: [Ingress]
---
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: orchestrator
  labels:
    app.kubernetes.io/name: orchestrator
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: orchestrator
  policyTypes: [Ingress]
  ingress:
    # The public API, from anywhere.
    - ports:
        - protocol: TCP
          port: 50050
    - from:
        - namespaceSelector:
            matchLabels:
              kubernetes.io/metadata.name: monitoring
          podSelector:
            matchLabels:
              app.kubernetes.io/name: prometheus
      ports:
        - protocol: TCP
          port: 9450
---
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: coordinator
  labels:
    app.kubernetes.io/name: coordinator
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: coordinator
  policyTypes: [Ingress]
  ingress:
    - from:
        - podSelector:
            matchLabels:
              app.kubernetes.io/name: orchestrator
      ports:
        - protocol: TCP
          port: 50051
    - from:
        - namespaceSelector:
            matchLabels:
              kubernetes.io/metadata.name: monitoring
          podSelector:
            matchLabels:
              app.kubernetes.io/name: prometheus
      ports:
        - protocol: TCP
          port: 9451
---
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: grounding
  labels:
    app.kubernetes.io/name: grounding
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: grounding
  policyTypes: [Ingress]
  ingress:
    - from:
        - podSelector:
            matchLabels:
              app.kubernetes.io/name: orchestrator
      ports:
        - protocol: TCP
          port: 50052
    - from:
        - namespaceSelector:
            matchLabels:
              kubernetes.io/metadata.name: monitoring
          podSelector:
            matchLabels:
              app.kubernetes.io/name: prometheus
      ports:
        - protocol: TCP
          port: 9452
---
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: subtask-generator
  labels:
    app.kubernetes.io/name: subtask-generator
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: subtask-generator
  policyTypes: [Ingress]
  ingress:
    - from:
        - podSelector:
            matchLabels:
              app.kubernetes.io/name: orchestrator
      ports:
        - protocol: TCP
          port: 50053
    - from:
        - namespaceSelector:
            matchLabels:
              kubernetes.io/metadata.name: monitoring
          podSelector:
            matchLabels:
              app.kubernetes.io/name: prometheus
      ports:
        - protocol: TCP
          port: 9453
---
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: arm-gateway
  labels:
    app.kubernetes.io/name: arm-gateway
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: arm-gateway
  policyTypes: [Ingress]
  ingress:
    - from:
        - podSelector:
            matchLabels:
              app.kubernetes.io/name: orchestrator
      ports:
        - protocol: TCP
          port: 50054
    - from:
        - namespaceSelector:
            matchLabels:
              kubernetes.io/metadata.name: monitoring
          podSelector:
            matchLabels:
              app.kubernetes.io/name: prometheus
      ports:
        - protocol: TCP
          port: 9454
