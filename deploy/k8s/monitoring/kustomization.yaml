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
