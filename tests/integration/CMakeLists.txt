# Integration tests (GitHub issue 7, items 8-9): the five service binaries as processes on loopback, the sim
# cell, the public API only. Hermetic (port 0, temp task stores, fixed seeds) and bounded in time.
exs2d_cc_library(AREA integration NAME harness
  SRCS service_stack.cc task_client.cc arm_gateway_proxy.cc
  HDRS service_stack.h task_client.h arm_gateway_proxy.h
  PUBLIC_DEPS exs2d::tests::support exs2d::proto::orchestrator_v1 exs2d::proto::arm_v1 gRPC::grpc++
    absl::status absl::statusor absl::synchronization absl::time
  PRIVATE_DEPS exs2d::common::health_proto absl::strings)

set(_exs2d_integration_binaries exs2d_arm_gateway exs2d_grounding exs2d_subtask_generator exs2d_coordinator
    exs2d_orchestrator)

# name, timeout (s). Each test binary starts its own stack(s).
foreach(entry end_to_end:600 cancel:180 restart:300 grounding_failover:180 dependency_down:240 arm_fault:180)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 timeout)
  exs2d_cc_test(AREA integration NAME ${name}
    SRCS ${name}_test.cc
    DEPS exs2d::integration::harness
    LABELS integration
    TIMEOUT ${timeout})
  # The tests start the service binaries: build them first (those that exist as targets yet).
  foreach(binary IN LISTS _exs2d_integration_binaries)
    if(TARGET ${binary} AND TARGET exs2d_integration_${name}_test)
      add_dependencies(exs2d_integration_${name}_test ${binary})
    endif()
  endforeach()
endforeach()

# Issue 17 point 1: the hostile requests of the issue against the real processes.
exs2d_cc_test(AREA integration NAME request_limits
  SRCS request_limits_test.cc
  DEPS exs2d::integration::harness exs2d::proto::subtask_v1 exs2d::proto::coordination_v1 absl::strings absl::time
  LABELS integration
  TIMEOUT 180)
foreach(binary IN LISTS _exs2d_integration_binaries)
  if(TARGET ${binary} AND TARGET exs2d_integration_request_limits_test)
    add_dependencies(exs2d_integration_request_limits_test ${binary})
  endif()
endforeach()

# Metrics: the stack with /metrics on, promtool and a real Prometheus server (Debian `prometheus`).
exs2d_cc_test(AREA integration NAME metrics
  SRCS metrics_test.cc
  DEPS exs2d::integration::harness exs2d::common::server_testing PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json
    absl::strings
  LABELS integration
  TIMEOUT 240)
foreach(binary IN LISTS _exs2d_integration_binaries)
  if(TARGET ${binary})
    add_dependencies(exs2d_integration_metrics_test ${binary})
  endif()
endforeach()

# The console in headless Chromium against tools/stack.sh (exit 77 = skipped without chromium).
if(EXS2D_BUILD_TESTS)
  add_test(NAME integration.console
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/console_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(integration.console PROPERTIES LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77
    RESOURCE_LOCK exs2d_stack)
endif()

# The shipped Prometheus config and Grafana dashboard (deploy/prometheus, deploy/grafana). --syntax-only: the
# configs name the metrics token's file where the deployment mounts it (/etc/prometheus/secrets), which this
# machine has not; integration.metrics runs a real Prometheus with such a file.
if(EXS2D_BUILD_TESTS)
  add_test(NAME deploy.prometheus_configs
    COMMAND promtool check config --syntax-only ${PROJECT_SOURCE_DIR}/deploy/prometheus/prometheus-compose.yml
      ${PROJECT_SOURCE_DIR}/deploy/k8s/monitoring/prometheus.yml)
  add_test(NAME deploy.grafana_dashboard COMMAND ${PROJECT_SOURCE_DIR}/deploy/grafana/check-dashboard)
  set_tests_properties(deploy.prometheus_configs deploy.grafana_dashboard PROPERTIES LABELS unit TIMEOUT 60)
  # The compose certs script (deploy/certs/exs2d-certs) against a real orchestrator with mutual TLS and a token
  # file on loopback port 0: the client certificate and token are accepted, calls without them refused.
  add_test(NAME deploy.certs
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy_certs_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(deploy.certs PROPERTIES LABELS unit TIMEOUT 60)
  # docker-compose.yml's security wiring without Docker (deploy/certs/loopback-check): the five services as
  # processes with compose's TLS and token settings and the certs service's material, one task over TLS with
  # the API token, and every /metrics port refusing a request without the metrics token.
  add_test(NAME deploy.compose_loopback COMMAND ${PROJECT_SOURCE_DIR}/deploy/certs/loopback-check ${PROJECT_BINARY_DIR})
  set_tests_properties(deploy.compose_loopback PROPERTIES LABELS integration TIMEOUT 240)
endif()

# The hardware dry run (issue 15): the elephant backend against fake Pro 630 controllers and the replay camera;
# it links the fake controller, the camera's session writer and the sim backend (to record the replayed frame).
if(TARGET exs2d_arm_gateway_elephant_fake_controller)
  # pro630_lab.yaml with fake controllers at its park poses and the replay camera (lab_cell.h).
  exs2d_cc_library(AREA integration NAME lab_cell
    SRCS lab_cell.cc
    HDRS lab_cell.h
    PUBLIC_DEPS exs2d::arm_gateway::elephant_fake_controller absl::statusor
    PRIVATE_DEPS exs2d::tests::support exs2d::common::cell absl::status absl::strings)

  exs2d_cc_test(AREA integration NAME hardware_dry_run
    SRCS hardware_dry_run_test.cc
    DEPS exs2d::integration::harness exs2d::integration::lab_cell exs2d::arm_gateway::camera
      exs2d::arm_gateway::service exs2d::arm_gateway::sim_cell exs2d::arm_gateway::sim exs2d::common::cell
      absl::strings
    LABELS integration
    TIMEOUT 300)
  foreach(binary IN LISTS _exs2d_integration_binaries)
    if(TARGET ${binary})
      add_dependencies(exs2d_integration_hardware_dry_run_test ${binary})
    endif()
  endforeach()

  # Issue 15 point 2: hand-eye views taken by moving the arm through the gateway (tools/calibrate), on the
  # elephant backend with a fake controller and the replay camera; then exs2d_calibrate handeye on them.
  exs2d_cc_test(AREA integration NAME handeye_capture
    SRCS handeye_capture_test.cc
    DEPS exs2d::integration::harness exs2d::integration::lab_cell exs2d::arm_gateway::camera
      exs2d::calibrate::handeye_capture exs2d::calibrate::calibration exs2d::common::cell_model yaml-cpp
      absl::strings
    LABELS integration
    TIMEOUT 180)
  add_dependencies(exs2d_integration_handeye_capture_test exs2d_arm_gateway exs2d_calibrate)
endif()

# Until the arm gateway has sim.fault_injection the arm_fault test skips itself: let ctest say so.
set_tests_properties(integration.arm_fault PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
