# The lab cell with the two Elephant Robotics Pro 630 arms instead of the simulated one. Configuration only
# (deploy/check-manifests checks that this file changes nothing but environment variables):
#
#   docker-compose -f docker-compose.yml -f deploy/compose/hardware.yml up -d
#
# The controllers' addresses are per arm in the cell file (arms[].hardware.host/port in
# deploy/cells/pro630_lab.yaml, mounted read-only into the containers): set them there first.
services:
  arm_gateway:
    environment:
      EXS2D_ARM_GATEWAY_BACKEND: elephant
      EXS2D_ARM_GATEWAY_CELL: /etc/exs2d/cells/pro630_lab.yaml
  coordinator:
    environment:
      EXS2D_COORDINATOR_CELL: /etc/exs2d/cells/pro630_lab.yaml
  orchestrator:
    environment:
      EXS2D_ORCHESTRATOR_CELL_ID: pro630_lab
      EXS2D_ORCHESTRATOR_CELL_SIMULATED: "false"
