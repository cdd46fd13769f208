# ExS2D container image (docs/architecture.md §8). Build from the repository root:
#
#   docker build -f deploy/docker/Dockerfile -t exs2d:latest .
#   docker build -f deploy/docker/Dockerfile --target grounding -t exs2d-grounding:latest .   # one service
#
# Stages:
#   build    debian:12 with tools/debian-packages.txt (the same list ./exs2d installs), the same CMake
#            configure as ./exs2d build (Release, Ninja) with tests and benchmarks off, and only the service
#            binaries, exs2dctl and exs2d_health_probe built.
#   runtime  debian:12-slim with only tools/debian-runtime-packages.txt, every binary, the sample configs
#            under /etc/exs2d, the cell files under /etc/exs2d/cells, a non-root user (uid 10001).
#   orchestrator | coordinator | grounding | subtask_generator | arm_gateway
#            the runtime image with that service as its default command.
#
# Why one runtime image for all five services: they share ~95% of their libraries (gRPC, protobuf, Abseil,
# OpenCV, yaml-cpp), so per-service images would each repeat the same 150+ MB of layers while saving only
# MuJoCo/OSMesa (arm gateway) and OMPL/FCL (coordinator). One image is built, pulled and scanned once; the
# per-service targets are one metadata layer each on top of it, and the entrypoint maps a service name to
# its binary and config file (deploy/docker/entrypoint.sh).
#
# Only classic Dockerfile syntax is used (no BuildKit mounts), so `docker-compose build` with the legacy
# builder works too. deploy/docker/Dockerfile.dockerignore keeps build trees and node_modules out of the
# context under BuildKit; copy it to the repository root as .dockerignore for the legacy builder.

ARG DEBIAN_IMAGE=debian:12
ARG DEBIAN_RUNTIME_IMAGE=debian:12-slim

FROM ${DEBIAN_IMAGE} AS build
ARG JOBS=
ENV DEBIAN_FRONTEND=noninteractive
COPY tools/debian-packages.txt /tmp/debian-packages.txt
# Same parsing as ./exs2d's debian_packages(): drop comments and blank lines.
RUN apt-get update -q \
 && grep -v '^\s*#' /tmp/debian-packages.txt | sed 's/\s*#.*//' | grep -v '^\s*$' \
    | xargs apt-get install -y -q --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
COPY CMakeLists.txt ./
COPY cmake/ cmake/
COPY proto/ proto/
COPY common/ common/
COPY services/ services/
COPY clients/ clients/
COPY tools/ tools/
COPY deploy/ deploy/
# ccache would only fill a layer nobody reuses.
RUN rm -rf tools/buf/node_modules clients/node/node_modules \
 && export CCACHE_DISABLE=1 \
 && cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DEXS2D_BUILD_TESTS=OFF -DEXS2D_BUILD_BENCHMARKS=OFF \
 && cmake --build /build -j "${JOBS:-$(nproc)}" --target \
      exs2d_orchestrator exs2d_coordinator exs2d_grounding exs2d_subtask_generator exs2d_arm_gateway \
      exs2d_ctl exs2d_health_probe exs2d_bench \
 && strip --strip-unneeded /build/bin/*

# Sample configs, one file per service, named as the entrypoint expects them; the cell files beside them.
# /out/share/exs2d mirrors the repository's data files (cells, robot model, prompt templates, sample YAML) so
# that relative paths in the sample configs (cell: deploy/cells/sim_default.yaml) resolve from the working
# directory /usr/share/exs2d exactly as they do from a checkout.
RUN mkdir -p /out/etc/exs2d /out/share/exs2d \
 && for service in orchestrator coordinator grounding subtask_generator arm_gateway; do \
      cp "services/${service}/config.yaml" "/out/etc/exs2d/${service}.yaml" || exit 1; \
    done \
 && cp -r deploy/cells deploy/robots /out/etc/exs2d/ \
 && find deploy/cells deploy/robots services -type f \
      \( -name '*.yaml' -o -name '*.txt' -o -name '*.json' -o -name '*.urdf' -o -name '*.xml' \) \
      ! -name CMakeLists.txt ! -path '*/test/*' ! -path '*/testdata/*' \
      -exec cp --parents {} /out/share/exs2d/ \;

FROM ${DEBIAN_RUNTIME_IMAGE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY tools/debian-runtime-packages.txt /tmp/debian-runtime-packages.txt
RUN apt-get update -q \
 && grep -v '^\s*#' /tmp/debian-runtime-packages.txt | sed 's/\s*#.*//' | grep -v '^\s*$' \
    | xargs apt-get install -y -q --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/debian-runtime-packages.txt \
 && groupadd --system --gid 10001 exs2d \
 && useradd --system --uid 10001 --gid exs2d --home-dir /var/lib/exs2d --shell /usr/sbin/nologin exs2d \
 && mkdir -p /var/lib/exs2d /data /etc/exs2d/tls /etc/exs2d/secrets /models \
 && chown exs2d:exs2d /var/lib/exs2d /data

COPY --from=build /build/bin/exs2d_orchestrator /usr/local/bin/exs2d_orchestrator
COPY --from=build /build/bin/exs2d_coordinator /usr/local/bin/exs2d_coordinator
COPY --from=build /build/bin/exs2d_grounding /usr/local/bin/exs2d_grounding
COPY --from=build /build/bin/exs2d_subtask_generator /usr/local/bin/exs2d_subtask_generator
COPY --from=build /build/bin/exs2d_arm_gateway /usr/local/bin/exs2d_arm_gateway
COPY --from=build /build/bin/exs2dctl /usr/local/bin/exs2dctl
COPY --from=build /build/bin/exs2d_health_probe /usr/local/bin/exs2d_health_probe
# The benchmark, for the Indexed Job of deploy/k8s/bench (one shard per pod, then exs2d_bench --merge).
COPY --from=build /build/bin/exs2d_bench /usr/local/bin/exs2d_bench
COPY --from=build /out/etc/exs2d/ /etc/exs2d/
COPY --from=build /out/share/exs2d/ /usr/share/exs2d/
COPY deploy/docker/entrypoint.sh /usr/local/bin/exs2d-entrypoint
# The one-shot certificate maker of compose's `certs` service (and of the manual Kubernetes Secret path).
COPY deploy/certs/exs2d-certs /usr/local/bin/exs2d-certs

# Container defaults (each overridable at run time): listen on every interface, keep the task store on the
# /data volume. The sample configs say 127.0.0.1 for local runs.
ENV EXS2D_CONFIG_DIR=/etc/exs2d \
    EXS2D_ORCHESTRATOR_SERVER_HOST=0.0.0.0 \
    EXS2D_COORDINATOR_SERVER_HOST=0.0.0.0 \
    EXS2D_GROUNDING_SERVER_HOST=0.0.0.0 \
    EXS2D_SUBTASK_GENERATOR_SERVER_HOST=0.0.0.0 \
    EXS2D_ARM_GATEWAY_SERVER_HOST=0.0.0.0 \
    EXS2D_ORCHESTRATOR_STORE_PATH=/data/tasks.db

USER 10001:10001
# Relative paths in the configs resolve here (see /out/share/exs2d above).
WORKDIR /usr/share/exs2d
EXPOSE 50050 50051 50052 50053 50054
# Through /bin/sh so the script needs no exec bit; it execs the service, which becomes PID 1 and gets SIGTERM.
ENTRYPOINT ["/bin/sh", "/usr/local/bin/exs2d-entrypoint"]
CMD ["--help"]

FROM runtime AS orchestrator
EXPOSE 50050
CMD ["orchestrator"]
HEALTHCHECK --interval=10s --timeout=5s --start-period=30s --retries=3 \
  CMD exs2d_health_probe --addr=127.0.0.1:50050 --timeout_s=3 || exit 1

FROM runtime AS coordinator
EXPOSE 50051
CMD ["coordinator"]
HEALTHCHECK --interval=10s --timeout=5s --start-period=30s --retries=3 \
  CMD exs2d_health_probe --addr=127.0.0.1:50051 --timeout_s=3 || exit 1

FROM runtime AS grounding
EXPOSE 50052
CMD ["grounding"]
HEALTHCHECK --interval=10s --timeout=5s --start-period=60s --retries=3 \
  CMD exs2d_health_probe --addr=127.0.0.1:50052 --timeout_s=3 || exit 1

FROM runtime AS subtask_generator
EXPOSE 50053
CMD ["subtask_generator"]
HEALTHCHECK --interval=10s --timeout=5s --start-period=30s --retries=3 \
  CMD exs2d_health_probe --addr=127.0.0.1:50053 --timeout_s=3 || exit 1

FROM runtime AS arm_gateway
EXPOSE 50054
CMD ["arm_gateway"]
HEALTHCHECK --interval=10s --timeout=5s --start-period=60s --retries=3 \
  CMD exs2d_health_probe --addr=127.0.0.1:50054 --timeout_s=3 || exit 1

# The default target (no --target): the all-services image; compose and k8s pick the service by command.
FROM runtime
