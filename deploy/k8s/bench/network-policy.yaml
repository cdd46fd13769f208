# The bench pods serve nothing: their services listen on the pod's loopback only, and no ingress is allowed.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: bench-default-deny-ingress
spec:
  podSelector: {}
  policyTypes:
    - Ingress
