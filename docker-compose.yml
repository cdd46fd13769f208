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
# is published on 127.0.0.1:9450. deploy/prometheus/prometheus-compose.yml scrapes them (grounding replicas
# found by DNS), deploy/grafana/exs2d-dashboard.json shows them.
#
# Configuration is the services' own sample files, mounted read-only, plus environment overrides
# (EXS2D_<SERVICE>_<KEY>); the hardware override changes only configuration.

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

services:
  arm_gateway:
    <<: *exs2d-service
    command: ["arm_gateway"]
    expose: ["9454"]  # /metrics (scrape from the exs2d network)
    environment:
      EXS2D_ARM_GATEWAY_SERVER_METRICS_PORT: "9454"   # Prometheus /metrics
      EXS2D_ARM_GATEWAY_BACKEND: sim
      EXS2D_ARM_GATEWAY_CELL: /etc/exs2d/cells/sim_default.yaml
    volumes:
      - ./services/arm_gateway/config.yaml:/etc/exs2d/arm_gateway.yaml:ro
      - ./deploy/cells:/etc/exs2d/cells:ro
      - ./deploy/robots:/etc/exs2d/robots:ro
    healthcheck:
      <<: *healthcheck-timing
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50054 --timeout_s=3 || exit 1"]

  coordinator:
    <<: *exs2d-service
    command: ["coordinator"]
    expose: ["9451"]  # /metrics (scrape from the exs2d network)
    environment:
      EXS2D_COORDINATOR_SERVER_METRICS_PORT: "9451"   # Prometheus /metrics
      EXS2D_COORDINATOR_CELL: /etc/exs2d/cells/sim_default.yaml
    volumes:
      - ./services/coordinator/config.yaml:/etc/exs2d/coordinator.yaml:ro
      - ./deploy/cells:/etc/exs2d/cells:ro
      - ./deploy/robots:/etc/exs2d/robots:ro
    healthcheck:
      <<: *healthcheck-timing
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50051 --timeout_s=3 || exit 1"]

  grounding:
    <<: *exs2d-service
    command: ["grounding"]
    expose: ["9452"]  # /metrics (scrape from the exs2d network)
    deploy:
      replicas: 3
    environment:
      EXS2D_GROUNDING_SERVER_METRICS_PORT: "9452"   # Prometheus /metrics
      # Aged connections make the orchestrator re-resolve grounding and spread load over new replicas.
      EXS2D_GROUNDING_SERVER_MAX_CONNECTION_AGE_S: "60"
      EXS2D_GROUNDING_SERVER_MAX_CONNECTION_AGE_GRACE_S: "30"
    volumes:
      - ./services/grounding/config.yaml:/etc/exs2d/grounding.yaml:ro
    healthcheck:
      <<: *healthcheck-timing
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50052 --timeout_s=3 || exit 1"]

  subtask_generator:
    <<: *exs2d-service
    command: ["subtask_generator"]
    expose: ["9453"]  # /metrics (scrape from the exs2d network)
    environment:
      EXS2D_SUBTASK_GENERATOR_SERVER_METRICS_PORT: "9453"   # Prometheus /metrics
      # rules: the embedded generator; vlm: an OpenAI-compatible endpoint (EXS2D_VLM_BASE_URL, EXS2D_VLM_MODEL);
      # the key comes from the caller's environment, never from a file in the repository.
      EXS2D_SUBTASK_GENERATOR_BACKEND: ${EXS2D_SUBTASK_BACKEND:-rules}
      EXS2D_SUBTASK_GENERATOR_VLM_BASE_URL: ${EXS2D_VLM_BASE_URL:-http://127.0.0.1:8000/v1}
      EXS2D_SUBTASK_GENERATOR_VLM_MODEL: ${EXS2D_VLM_MODEL:-Qwen/Qwen2.5-VL-7B-Instruct}
      EXS2D_VLM_API_KEY: ${EXS2D_VLM_API_KEY:-}
    volumes:
      - ./services/subtask_generator/config.yaml:/etc/exs2d/subtask_generator.yaml:ro
    healthcheck:
      <<: *healthcheck-timing
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50053 --timeout_s=3 || exit 1"]

  orchestrator:
    <<: *exs2d-service
    command: ["orchestrator"]
    expose: ["9450"]  # /metrics (scrape from the exs2d network)
    depends_on:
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
      EXS2D_ORCHESTRATOR_STORE_PATH: /data/tasks.db
      EXS2D_ORCHESTRATOR_CELL_ID: sim_default
      EXS2D_ORCHESTRATOR_CELL_SIMULATED: "true"
      EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TARGET: arm_gateway:50054
      EXS2D_ORCHESTRATOR_GROUNDING_TARGET: dns:///grounding:50052
      EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TARGET: subtask_generator:50053
      EXS2D_ORCHESTRATOR_COORDINATOR_TARGET: coordinator:50051
    volumes:
      - ./services/orchestrator/config.yaml:/etc/exs2d/orchestrator.yaml:ro
      - task-store:/data
    ports:
      - "127.0.0.1:${EXS2D_API_PORT:-50050}:50050"
      - "127.0.0.1:${EXS2D_METRICS_PORT:-9450}:9450"   # /metrics and the console
    healthcheck:
      <<: *healthcheck-timing
      test: ["CMD-SHELL", "exs2d_health_probe --addr=127.0.0.1:50050 --timeout_s=3 || exit 1"]

networks:
  exs2d: {}

volumes:
  task-store: {}
