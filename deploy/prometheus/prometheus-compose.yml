# Prometheus scraping the compose stack (docker-compose.yml): run it on the exs2d network with the metrics
# token and the CA certificate the `certs` service wrote into the volume exs2d_tls-prometheus (owned by uid
# 10001, mode 0600): every /metrics port is HTTPS with its service's certificate (server.metrics_tls), whose
# SAN is the compose service name, e.g.
#   docker run -d --network exs2d_exs2d -p 127.0.0.1:9090:9090 --user 10001:10001 \
#     -v exs2d_tls-prometheus:/etc/prometheus/secrets:ro \
#     -v "$PWD/deploy/prometheus/prometheus-compose.yml:/etc/prometheus/prometheus.yml:ro" prom/prometheus
# or with Debian's prometheus package on the host against tools/stack.sh (see prometheus-loopback.yml).
# Grounding replicas are found by DNS (one A record per replica), so `--scale grounding=N` needs no edit.
# Checked by `promtool check config` in ctest (deploy.prometheus_configs).
global:
  scrape_interval: 5s
  evaluation_interval: 5s
scrape_configs:
  - job_name: orchestrator
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/secrets/ca.crt
      server_name: orchestrator
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics.token
    static_configs:
      - targets: ['orchestrator:9450']
  - job_name: coordinator
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/secrets/ca.crt
      server_name: coordinator
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics.token
    static_configs:
      - targets: ['coordinator:9451']
  - job_name: subtask_generator
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/secrets/ca.crt
      server_name: subtask_generator
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics.token
    static_configs:
      - targets: ['subtask_generator:9453']
  - job_name: arm_gateway
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/secrets/ca.crt
      server_name: arm_gateway
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics.token
    static_configs:
      - targets: ['arm_gateway:9454']
  - job_name: grounding
    scheme: https
    tls_config:
      ca_file: /etc/prometheus/secrets/ca.crt
      server_name: grounding
    authorization:
      credentials_file: /etc/prometheus/secrets/metrics.token
    dns_sd_configs:
      - names: ['grounding']
        type: A
        port: 9452
        refresh_interval: 15s
