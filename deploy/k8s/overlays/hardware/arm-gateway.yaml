# The Pro 630 backend on the lab cell file. The controllers' addresses are per arm in that file
# (arms[].hardware.host/port of deploy/cells/pro630_lab.yaml; edit it, then deploy/k8s/sync-configs).
# Mutual TLS and the bearer token come from the base, as for every service.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: arm-gateway
spec:
  template:
    spec:
      containers:
        - name: arm-gateway
          env:
            - name: EXS2D_ARM_GATEWAY_BACKEND
              value: elephant
            - name: EXS2D_ARM_GATEWAY_CELL
              value: /etc/exs2d/cells/pro630_lab.yaml
