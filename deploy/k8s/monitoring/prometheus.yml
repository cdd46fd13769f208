# Prometheus scraping ExS2D on Kubernetes (deploy/prometheus/README.md), for the Prometheus this folder deploys
# in namespace `monitoring` (the NetworkPolicy of deploy/k8s/base admits exactly those pods to the metrics
# ports). deploy/k8s/base/metrics-services.yaml gives each service a headless `<name>-metrics` Service on its
# /metrics port, so that name has one A record per ready pod:
# dns_sd finds every replica (the grounding HPA's included) without the Kubernetes API, RBAC or
# kubernetes_sd_configs. One job per service; both overlays' namespaces (exs2d-sim, exs2d-lab) are listed,
# and a namespace that is not deployed simply has no targets. Labels: job = service, namespace from the name.
# Checked by `promtool check config` (ctest deploy.prometheus_configs) and by deploy/check-manifests (each name
# is a Service of an overlay in that namespace, each port its workload's `metrics` containerPort). Every
# metrics port requires the metrics token (server.metrics_auth.token_file, deploy/k8s/base: exs2d-tokens
# metrics-token); this Prometheus presents it from its exs2d-metrics-token Secret (kustomization.yaml). Every
# metrics port is HTTPS with its service's certificate (server.metrics_tls; SAN the short Service name, which
# server_name names, since dns_sd targets are pod IPs); this Prometheus trusts the CAs in its exs2d-ca-bundle
# Secret (each overlay namespace's exs2d-ca ca.crt, concatenated).
global:
  scrape_interval: 15s
  evaluation_interval: 15s
scrape_configs:
  - job_name: orchestrator
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/ca/ca.crt
      server_name: orchestrator
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics-token
    dns_sd_configs:
      - names: ['orchestrator-metrics.exs2d-sim.svc.cluster.local', 'orchestrator-metrics.exs2d-lab.svc.cluster.local']
        type: A
        port: 9450
        refresh_interval: 30s
    relabel_configs:
      - source_labels: [__meta_dns_name]
        regex: '[^.]+\.([^.]+)\.svc\.cluster\.local'
        target_label: namespace
  - job_name: coordinator
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/ca/ca.crt
      server_name: coordinator
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics-token
    dns_sd_configs:
      - names: ['coordinator-metrics.exs2d-sim.svc.cluster.local', 'coordinator-metrics.exs2d-lab.svc.cluster.local']
        type: A
        port: 9451
        refresh_interval: 30s
    relabel_configs:
      - source_labels: [__meta_dns_name]
        regex: '[^.]+\.([^.]+)\.svc\.cluster\.local'
        target_label: namespace
  - job_name: grounding
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/ca/ca.crt
      server_name: grounding
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics-token
    dns_sd_configs:
      - names: ['grounding-metrics.exs2d-sim.svc.cluster.local', 'grounding-metrics.exs2d-lab.svc.cluster.local']
        type: A
        port: 9452
        refresh_interval: 30s
    relabel_configs:
      - source_labels: [__meta_dns_name]
        regex: '[^.]+\.([^.]+)\.svc\.cluster\.local'
        target_label: namespace
  - job_name: subtask_generator
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/ca/ca.crt
      server_name: subtask-generator
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics-token
    dns_sd_configs:
      - names: ['subtask-generator-metrics.exs2d-sim.svc.cluster.local', 'subtask-generator-metrics.exs2d-lab.svc.cluster.local']
        type: A
        port: 9453
        refresh_interval: 30s
    relabel_configs:
      - source_labels: [__meta_dns_name]
        regex: '[^.]+\.([^.]+)\.svc\.cluster\.local'
        target_label: namespace
  - job_name: arm_gateway
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/ca/ca.crt
      server_name: arm-gateway
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics-token
    dns_sd_configs:
      - names: ['arm-gateway-metrics.exs2d-sim.svc.cluster.local', 'arm-gateway-metrics.exs2d-lab.svc.cluster.local']
        type: A
        port: 9454
        refresh_interval: 30s
    relabel_configs:
      - source_labels: [__meta_dns_name]
        regex: '[^.]+\.([^.]+)\.svc\.cluster\.local'
        target_label: namespace
