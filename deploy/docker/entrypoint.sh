#!/bin/sh
# Container entrypoint of the ExS2D image (deploy/docker/Dockerfile): maps a service name to its binary and
# its config file, then execs it so that the service is PID 1 and receives SIGTERM for a graceful shutdown.
#
#   exs2d-entrypoint <service> [extra flags]    service: orchestrator coordinator grounding
#                                                         subtask_generator arm_gateway
#   exs2d-entrypoint exs2d_health_probe ...     any other exs2d binary (or command) runs as given
#
# The config file is $EXS2D_CONFIG_DIR/<service>.yaml (default /etc/exs2d), unless EXS2D_<SERVICE>_CONFIG
# names another one or the extra flags carry --config. Every config key is overridable by environment
# (EXS2D_<SERVICE>_<KEY>), which is how compose and Kubernetes configure the containers.
set -eu

usage() {
  echo "usage: exs2d-entrypoint <orchestrator|coordinator|grounding|subtask_generator|arm_gateway> [flags]" >&2
  echo "       exs2d-entrypoint <command> [args]   (e.g. exs2d_health_probe --addr=127.0.0.1:50052)" >&2
}

if [ "$#" -eq 0 ] || [ "$1" = "--help" ] || [ "$1" = "-h" ]; then
  usage
  exit 0
fi

service="$1"
shift
case "$service" in
  orchestrator | coordinator | grounding | subtask_generator | arm_gateway)
    binary="/usr/local/bin/exs2d_${service}"
    upper="$(echo "$service" | tr '[:lower:]' '[:upper:]')"
    explicit="$(printenv "EXS2D_${upper}_CONFIG" || true)"
    for arg in "$@"; do
      case "$arg" in --config | --config=*) exec "$binary" "$@" ;; esac
    done
    if [ -n "$explicit" ]; then
      exec "$binary" --config "$explicit" "$@"
    fi
    exec "$binary" --config "${EXS2D_CONFIG_DIR:-/etc/exs2d}/${service}.yaml" "$@"
    ;;
  *)
    exec "$service" "$@"
    ;;
esac
