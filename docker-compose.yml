# ExS2D on one machine (docs/architecture.md §8): the five services with the simulated cell, grounding scaled out.
#
#   docker-compose build                      # one image (deploy/docker/Dockerfile), used by every service
#   docker-compose up -d                      # sim cell; the API on 127.0.0.1:50050
#   docker-compose up -d --scale grounding=4  # more grounding replicas (picked up by the orchestrator)
#   docker-compose -f docker-compose.yml -f deploy/compose/hardware.yml up -d   # the two Pro 630 arms
#   docker-compose down                       # the task store volume survives; `down -v` deletes it
#
# Written for the Compose Specification as docker-compose 1.29 reads it (no `version:` key):
# deploy.replicas is honoured by `up` since 1.27, depends_on conditions and x- extension fields are part of
# the specification. Validate with `docker-compose config -q` (./exs2d test does, for every variant).
#
# Round-robin grounding: Docker's DNS answers the service name with one address per replica, and the
# orchestrator's grounding target dns:///grounding:50052 load-balances over all of them (round_robin in
# common/client ChannelFactory). New replicas are seen when the orchestrator re-resolves: on a broken
# connection, and when the grounding servers age their connections (server.max_connection_age_s below).
#
# Metrics: every service serves Prometheus /metrics on its own port (orchestrator 9450, coordinator 9451,
# grounding 9452, subtask generator 9453, arm gateway 9454), exposed on the exs2d network; the orchestrator's
# is published on 127.0.0.1:9450. Each is HTTPS with the service's own certificate (server.metrics_tls) and
# answers only a request bearing metrics.token (below; a browser on the console, https://127.0.0.1:9450/,
# asks for it as the password and must trust the stack's ca.crt). deploy/prometheus/prometheus-compose.yml
# scrapes them with the token and the CA (grounding replicas found by DNS),
# deploy/grafana/exs2d-dashboard.json shows them.
#
# Configuration is the services' own sample files, mounted read-only, plus environment overrides
# (EXS2D_<SERVICE>_<KEY>); the hardware override changes only configuration.
#
# Secure by default (docs/deployment.md, "Security"): the one-shot `certs` service (deploy/certs/exs2d-certs in
# the image) writes, once, into the named volume `tls`: a CA, a key + certificate per service (SAN: its compose
# service name, localhost, 127.0.0.1), the orchestrator's client certificate for its outbound calls, and two
# random tokens (`openssl rand -hex 32`): api.token (what clients of the public API present), internal.token
# (what the orchestrator presents to the four inner services) and metrics.token (what every /metrics port and
# the orchestrator's console require; a Prometheus gets it and ca.crt alone, in the volume `tls-prometheus`). Only `certs` mounts `tls` (it also holds the CA
# key); it copies into one volume per service, `tls-<service>`, the CA certificate and only that service's own
# files (--export), so no container holds another service's key or a token it does not use: the inner services
# get their certificate and internal.token, the orchestrator its server and client certificates and both
# tokens. Re-runs keep every existing file; `down -v` deletes the volumes and so makes new ones. Every service
# waits for it, mounts its own volume read-only at /etc/exs2d/tls, serves TLS,
# verifies client certificates against the CA (the inner services require one: mutual TLS; the orchestrator's
# public port accepts clients without one, they authenticate with the token) and requires a bearer token on
# every RPC but health and reflection. The orchestrator calls the inner services over TLS with its client
# certificate and internal.token. An outside client takes the CA and the API token out of the
# orchestrator's volume:
#
#   docker-compose exec orchestrator cat /etc/exs2d/tls/ca.crt > exs2d-ca.crt
#   docker-compose exec orchestrator cat /etc/exs2d/tls/api.token > exs2d-api.token
#   exs2dctl list --address=localhost:50050 --tls_ca=exs2d-ca.crt --token="$(cat exs2d-api.token)"
#
# (tools/stack.sh and ./exs2d demo stay plaintext on loopback.)

x-exs2d-service: &exs2d-service
  image: ${EXS2D_IMAGE:-exs2d:latest}
  # Every service names the same build so `up` never tries to pull an image another service builds; after
  # the first, the other builds are layer-cache hits.
  build:
    context: .
    dockerfile: deploy/docker/Dockerfile
  restart: unless-stopped
  init: false          # the services handle SIGTERM themselves (graceful shutdown) and spawn no children
  stop_grace_period: 15s
  networks: [exs2d]

x-healthcheck-timing: &healthcheck-timing
  interval: 5s
  timeout: 5s
  retries: 5
  start_period: 30s

# Everything the TLS volumes hold is made by `certs` before any service starts.
x-after-certs: &after-certs
  certs:
    condition: service_completed_successfully


services:
  # One-shot: makes the CA, the certificates and the tokens into the `tls` volume, keeps what exists, copies
  # each service's own files into its `tls-<service>` volume, exits 0.
  # Root here only to write the fresh volume and keep the CA key (private/ca.key, mode 0600) from the services,
  # which run as uid 10001 and own their own keys and tokens (--owner). No network.
  certs:
    image: ${EXS2D_IMAGE:-exs2d:latest}
    build:
      context: .
      dockerfile: deploy/docker/Dockerfile
    command:
      - exs2d-certs
      - --out=/etc/exs2d/tls
      - --owner=10001:10001
      - --server=orchestrator=orchestrator,localhost,127.0.0.1
      - --server=coordinator=coordinator,localhost,127.0.0.1
      - --server=grounding=grounding,localhost,127.0.0.1
      - --server=subtask_generator=subtask_generator,localhost,127.0.0.1
      - --server=arm_gateway=arm_gateway,localhost,127.0.0.1
      - --client=orchestrator-client
      - --token=api
      - --token=internal
      - --token=metrics
      - --export=/export/arm_gateway=arm_gateway.crt,arm_gateway.key,internal.token,metrics.token
      - --export=/export/coordinator=coordinator.crt,coordinator.key,internal.token,metrics.token
      - --export=/export/grounding=grounding.crt,grounding.key,internal.token,metrics.token
      - --export=/export/subtask_generator=subtask_generator.crt,subtask_generator.key,internal.token,metrics.token
      - --export=/export/orchestrator=orchestrator.crt,orchestrator.key,orchestrator-client.crt,orchestrator-client.key,api.token,internal.token,metrics.token
      - --export=/export/prometheus=metrics.token
    user: "0:0"
    restart: "no"
    network_mode: none
    volumes:
      - tls:/etc/exs2d/tls
      - tls-arm_gateway:/export/arm_gateway
      - tls-coordinator:/export/coordinator
      - tls-grounding:/export/grounding
      - tls-subtask_generator:/export/subtask_generator
      - tls-orchestrator:/export/orchestrator
      - tls-prometheus:/export/prometheus

  arm_gateway:
    <<: *exs2d-service
    command: ["arm_gateway"]
    depends_on:
      <<: *after-certs
    expose: ["9454"]  # /metrics (scrape from the exs2d network)
    environment:
      EXS2D_ARM_GATEWAY_SERVER_METRICS_PORT: "9454"   # Prometheus /metrics
      EXS2D_ARM_GATEWAY_SERVER_METRICS_AUTH_TOKEN_FILE: /etc/exs2d/tls/metrics.token   # /metrics needs the metrics token
      EXS2D_ARM_GATEWAY_SERVER_METRICS_TLS: "true"   # /metrics over HTTPS with the gRPC port's certificate
      # Mutual TLS: this service's certificate, client certificates required (signed by the volume's CA),
      # and the orchestrator's token on every RPC but health and reflection.
      EXS2D_ARM_GATEWAY_SERVER_TLS_CERT_FILE: /etc/exs2d/tls/arm_gateway.crt
      EXS2D_ARM_GATEWAY_SERVER_TLS_KEY_FILE: /etc/exs2d/tls/arm_gateway.key
      EXS2D_ARM_GATEWAY_SERVER_TLS_CLIENT_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_ARM_GATEWAY_SERVER_TLS_REQUIRE_CLIENT_CERT: "true"
      EXS2D_ARM_GATEWAY_SERVER_TLS_ALLOWED_CLIENT_NAMES: orchestrator-client  # only the orchestrator calls
      EXS2D_ARM_GATEWAY_SERVER_AUTH_TOKEN_FILE: /etc/exs2d/tls/internal.token
      EXS2D_ARM_GATEWAY_BACKEND: sim
      EXS2D_ARM_GATEWAY_CELL: /etc/exs2d/cells/sim_default.yaml
    volumes:
      - ./services/arm_gateway/config.yaml:/etc/exs2d/arm_gateway.yaml:ro
      - tls-arm_gateway:/etc/exs2d/tls:ro
      - ./deploy/cells:/etc/exs2d/cells:ro
      - ./deploy/robots:/etc/exs2d/robots:ro
    healthcheck:
      <<: *healthcheck-timing
      # Over TLS with this service's own certificate as the client certificate (it has clientAuth).
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50054 --timeout_s=3 --tls_ca=/etc/exs2d/tls/ca.crt
             --tls_cert=/etc/exs2d/tls/arm_gateway.crt --tls_key=/etc/exs2d/tls/arm_gateway.key --tls_server_name=localhost
             || exit 1"]

  coordinator:
    <<: *exs2d-service
    command: ["coordinator"]
    depends_on:
      <<: *after-certs
    expose: ["9451"]  # /metrics (scrape from the exs2d network)
    environment:
      EXS2D_COORDINATOR_SERVER_METRICS_PORT: "9451"   # Prometheus /metrics
      EXS2D_COORDINATOR_SERVER_METRICS_AUTH_TOKEN_FILE: /etc/exs2d/tls/metrics.token   # /metrics needs the metrics token
      EXS2D_COORDINATOR_SERVER_METRICS_TLS: "true"   # /metrics over HTTPS with the gRPC port's certificate
      # Mutual TLS: this service's certificate, client certificates required (signed by the volume's CA),
      # and the orchestrator's token on every RPC but health and reflection.
      EXS2D_COORDINATOR_SERVER_TLS_CERT_FILE: /etc/exs2d/tls/coordinator.crt
      EXS2D_COORDINATOR_SERVER_TLS_KEY_FILE: /etc/exs2d/tls/coordinator.key
      EXS2D_COORDINATOR_SERVER_TLS_CLIENT_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_COORDINATOR_SERVER_TLS_REQUIRE_CLIENT_CERT: "true"
      EXS2D_COORDINATOR_SERVER_TLS_ALLOWED_CLIENT_NAMES: orchestrator-client  # only the orchestrator calls
      EXS2D_COORDINATOR_SERVER_AUTH_TOKEN_FILE: /etc/exs2d/tls/internal.token
      EXS2D_COORDINATOR_CELL: /etc/exs2d/cells/sim_default.yaml
    volumes:
      - ./services/coordinator/config.yaml:/etc/exs2d/coordinator.yaml:ro
      - tls-coordinator:/etc/exs2d/tls:ro
      - ./deploy/cells:/etc/exs2d/cells:ro
      - ./deploy/robots:/etc/exs2d/robots:ro
    healthcheck:
      <<: *healthcheck-timing
      # Over TLS with this service's own certificate as the client certificate (it has clientAuth).
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50051 --timeout_s=3 --tls_ca=/etc/exs2d/tls/ca.crt
             --tls_cert=/etc/exs2d/tls/coordinator.crt --tls_key=/etc/exs2d/tls/coordinator.key --tls_server_name=localhost
             || exit 1"]

  grounding:
    <<: *exs2d-service
    command: ["grounding"]
    depends_on:
      <<: *after-certs
    expose: ["9452"]  # /metrics (scrape from the exs2d network)
    deploy:
      replicas: 3
    environment:
      EXS2D_GROUNDING_SERVER_METRICS_PORT: "9452"   # Prometheus /metrics
      EXS2D_GROUNDING_SERVER_METRICS_AUTH_TOKEN_FILE: /etc/exs2d/tls/metrics.token   # /metrics needs the metrics token
      EXS2D_GROUNDING_SERVER_METRICS_TLS: "true"   # /metrics over HTTPS with the gRPC port's certificate
      # Mutual TLS: this service's certificate, client certificates required (signed by the volume's CA),
      # and the orchestrator's token on every RPC but health and reflection.
      EXS2D_GROUNDING_SERVER_TLS_CERT_FILE: /etc/exs2d/tls/grounding.crt
      EXS2D_GROUNDING_SERVER_TLS_KEY_FILE: /etc/exs2d/tls/grounding.key
      EXS2D_GROUNDING_SERVER_TLS_CLIENT_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_GROUNDING_SERVER_TLS_REQUIRE_CLIENT_CERT: "true"
      EXS2D_GROUNDING_SERVER_TLS_ALLOWED_CLIENT_NAMES: orchestrator-client  # only the orchestrator calls
      EXS2D_GROUNDING_SERVER_AUTH_TOKEN_FILE: /etc/exs2d/tls/internal.token
      # Aged connections make the orchestrator re-resolve grounding and spread load over new replicas.
      EXS2D_GROUNDING_SERVER_MAX_CONNECTION_AGE_S: "60"
      EXS2D_GROUNDING_SERVER_MAX_CONNECTION_AGE_GRACE_S: "30"
    volumes:
      - ./services/grounding/config.yaml:/etc/exs2d/grounding.yaml:ro
      - tls-grounding:/etc/exs2d/tls:ro
    healthcheck:
      <<: *healthcheck-timing
      # Over TLS with this service's own certificate as the client certificate (it has clientAuth).
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50052 --timeout_s=3 --tls_ca=/etc/exs2d/tls/ca.crt
             --tls_cert=/etc/exs2d/tls/grounding.crt --tls_key=/etc/exs2d/tls/grounding.key --tls_server_name=localhost
             || exit 1"]

  subtask_generator:
    <<: *exs2d-service
    command: ["subtask_generator"]
    depends_on:
      <<: *after-certs
    expose: ["9453"]  # /metrics (scrape from the exs2d network)
    environment:
      EXS2D_SUBTASK_GENERATOR_SERVER_METRICS_PORT: "9453"   # Prometheus /metrics
      EXS2D_SUBTASK_GENERATOR_SERVER_METRICS_AUTH_TOKEN_FILE: /etc/exs2d/tls/metrics.token   # /metrics needs the metrics token
      EXS2D_SUBTASK_GENERATOR_SERVER_METRICS_TLS: "true"   # /metrics over HTTPS with the gRPC port's certificate
      # Mutual TLS: this service's certificate, client certificates required (signed by the volume's CA),
      # and the orchestrator's token on every RPC but health and reflection.
      EXS2D_SUBTASK_GENERATOR_SERVER_TLS_CERT_FILE: /etc/exs2d/tls/subtask_generator.crt
      EXS2D_SUBTASK_GENERATOR_SERVER_TLS_KEY_FILE: /etc/exs2d/tls/subtask_generator.key
      EXS2D_SUBTASK_GENERATOR_SERVER_TLS_CLIENT_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_SUBTASK_GENERATOR_SERVER_TLS_REQUIRE_CLIENT_CERT: "true"
      EXS2D_SUBTASK_GENERATOR_SERVER_TLS_ALLOWED_CLIENT_NAMES: orchestrator-client  # only the orchestrator calls
      EXS2D_SUBTASK_GENERATOR_SERVER_AUTH_TOKEN_FILE: /etc/exs2d/tls/internal.token
      # rules: the embedded generator; vlm: an OpenAI-compatible endpoint (EXS2D_VLM_BASE_URL, EXS2D_VLM_MODEL);
      # the key comes from the caller's environment, never from a file in the repository.
      EXS2D_SUBTASK_GENERATOR_BACKEND: ${EXS2D_SUBTASK_BACKEND:-rules}
      EXS2D_SUBTASK_GENERATOR_VLM_BASE_URL: ${EXS2D_VLM_BASE_URL:-http://127.0.0.1:8000/v1}
      EXS2D_SUBTASK_GENERATOR_VLM_MODEL: ${EXS2D_VLM_MODEL:-Qwen/Qwen2.5-VL-7B-Instruct}
      EXS2D_VLM_API_KEY: ${EXS2D_VLM_API_KEY:-}
    volumes:
      - ./services/subtask_generator/config.yaml:/etc/exs2d/subtask_generator.yaml:ro
      - tls-subtask_generator:/etc/exs2d/tls:ro
    healthcheck:
      <<: *healthcheck-timing
      # Over TLS with this service's own certificate as the client certificate (it has clientAuth).
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50053 --timeout_s=3 --tls_ca=/etc/exs2d/tls/ca.crt
             --tls_cert=/etc/exs2d/tls/subtask_generator.crt --tls_key=/etc/exs2d/tls/subtask_generator.key --tls_server_name=localhost
             || exit 1"]

  orchestrator:
    <<: *exs2d-service
    command: ["orchestrator"]
    expose: ["9450"]  # /metrics (scrape from the exs2d network)
    depends_on:
      <<: *after-certs
      arm_gateway:
        condition: service_healthy
      coordinator:
        condition: service_healthy
      grounding:
        condition: service_healthy
      subtask_generator:
        condition: service_healthy
    environment:
      EXS2D_ORCHESTRATOR_SERVER_METRICS_PORT: "9450"   # Prometheus /metrics
      EXS2D_ORCHESTRATOR_SERVER_METRICS_AUTH_TOKEN_FILE: /etc/exs2d/tls/metrics.token   # /metrics needs the metrics token
      EXS2D_ORCHESTRATOR_SERVER_METRICS_TLS: "true"   # /metrics over HTTPS with the gRPC port's certificate
      EXS2D_ORCHESTRATOR_STORE_PATH: /data/tasks.db
      EXS2D_ORCHESTRATOR_CELL_ID: sim_default
      EXS2D_ORCHESTRATOR_CELL_SIMULATED: "true"
      EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TARGET: arm_gateway:50054
      EXS2D_ORCHESTRATOR_GROUNDING_TARGET: dns:///grounding:50052
      EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TARGET: subtask_generator:50053
      EXS2D_ORCHESTRATOR_COORDINATOR_TARGET: coordinator:50051
      # The public API: TLS, client certificates verified when presented (not required: outside clients
      # authenticate with a token from api.token).
      EXS2D_ORCHESTRATOR_SERVER_TLS_CERT_FILE: /etc/exs2d/tls/orchestrator.crt
      EXS2D_ORCHESTRATOR_SERVER_TLS_KEY_FILE: /etc/exs2d/tls/orchestrator.key
      EXS2D_ORCHESTRATOR_SERVER_TLS_CLIENT_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_ORCHESTRATOR_SERVER_TLS_REQUIRE_CLIENT_CERT: "false"
      EXS2D_ORCHESTRATOR_SERVER_AUTH_TOKEN_FILE: /etc/exs2d/tls/api.token
      # Outbound: TLS to each inner service with the orchestrator's client certificate and internal.token
      # (grounding's replicas all share grounding.crt, whose SAN is the service name dns:/// resolves).
      EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TLS_ENABLED: "true"
      EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TLS_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TLS_CERT_FILE: /etc/exs2d/tls/orchestrator-client.crt
      EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TLS_KEY_FILE: /etc/exs2d/tls/orchestrator-client.key
      EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TOKEN_FILE: /etc/exs2d/tls/internal.token
      EXS2D_ORCHESTRATOR_GROUNDING_TLS_ENABLED: "true"
      EXS2D_ORCHESTRATOR_GROUNDING_TLS_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_ORCHESTRATOR_GROUNDING_TLS_CERT_FILE: /etc/exs2d/tls/orchestrator-client.crt
      EXS2D_ORCHESTRATOR_GROUNDING_TLS_KEY_FILE: /etc/exs2d/tls/orchestrator-client.key
      EXS2D_ORCHESTRATOR_GROUNDING_TOKEN_FILE: /etc/exs2d/tls/internal.token
      EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TLS_ENABLED: "true"
      EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TLS_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TLS_CERT_FILE: /etc/exs2d/tls/orchestrator-client.crt
      EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TLS_KEY_FILE: /etc/exs2d/tls/orchestrator-client.key
      EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TOKEN_FILE: /etc/exs2d/tls/internal.token
      EXS2D_ORCHESTRATOR_COORDINATOR_TLS_ENABLED: "true"
      EXS2D_ORCHESTRATOR_COORDINATOR_TLS_CA_FILE: /etc/exs2d/tls/ca.crt
      EXS2D_ORCHESTRATOR_COORDINATOR_TLS_CERT_FILE: /etc/exs2d/tls/orchestrator-client.crt
      EXS2D_ORCHESTRATOR_COORDINATOR_TLS_KEY_FILE: /etc/exs2d/tls/orchestrator-client.key
      EXS2D_ORCHESTRATOR_COORDINATOR_TOKEN_FILE: /etc/exs2d/tls/internal.token
    volumes:
      - ./services/orchestrator/config.yaml:/etc/exs2d/orchestrator.yaml:ro
      - tls-orchestrator:/etc/exs2d/tls:ro
      - task-store:/data
    ports:
      - "127.0.0.1:${EXS2D_API_PORT:-50050}:50050"
      - "127.0.0.1:${EXS2D_METRICS_PORT:-9450}:9450"   # /metrics and the console
    healthcheck:
      <<: *healthcheck-timing
      # Over TLS with this service's own certificate as the client certificate (it has clientAuth).
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50050 --timeout_s=3 --tls_ca=/etc/exs2d/tls/ca.crt
             --tls_cert=/etc/exs2d/tls/orchestrator.crt --tls_key=/etc/exs2d/tls/orchestrator.key --tls_server_name=localhost
             || exit 1"]

networks:
  exs2d: {}

volumes:
  task-store: {}
  tls: {}   # the CA (and its key), every certificate and token (certs only); `down -v` deletes them all
  tls-arm_gateway: {}        # ca.crt + what that service reads, copied by certs (--export)
  tls-coordinator: {}
  tls-grounding: {}
  tls-subtask_generator: {}
  tls-orchestrator: {}
  tls-prometheus: {}   # ca.crt and metrics.token alone, for a Prometheus scraping the stack (deploy/prometheus)
