# Prometheus for ExS2D on Kubernetes, in namespace `monitoring` (deploy/prometheus/README.md):
#   kubectl create namespace monitoring
#   kubectl apply -k deploy/k8s/monitoring
# It scrapes every replica of the five services of both overlays by DNS (prometheus.yml). Set the Prometheus
# image your cluster pulls with an `images:` entry (name: prometheus) in an overlay of this folder; the
# Grafana dashboard is deploy/grafana/exs2d-dashboard.json.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: monitoring

labels:
  - pairs:
      app.kubernetes.io/part-of: exs2d
    includeSelectors: false

resources:
  - prometheus.yaml

configMapGenerator:
  - name: prometheus-config
    files:
      - prometheus.yml

secretGenerator:
  # PLACEHOLDER: the metrics token every ExS2D /metrics port requires (the value of exs2d-tokens/metrics-token
  # in the ExS2D namespaces). The services refuse to start on it; create the real Secret in this namespace
  # with the same value (docs/deployment.md, "Security").
  - name: exs2d-metrics-token
    files:
      - metrics-token=secrets/metrics-token.placeholder
  # PLACEHOLDER: the CA certificates the /metrics ports' certificates chain to (every /metrics port is HTTPS):
  # each ExS2D namespace's exs2d-ca ca.crt, concatenated. Until it is replaced, Prometheus cannot load its
  # scrape configs and says so; create it in this namespace (docs/deployment.md, "Kubernetes: metrics over HTTPS").
  - name: exs2d-ca-bundle
    files:
      - ca.crt=secrets/ca-bundle.placeholder
