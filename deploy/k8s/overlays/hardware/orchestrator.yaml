# A hardware cell runs one task at a time. Mutual TLS to the inner services and tokens (its own clients' and
# the one it presents) come from the base, as in the sim overlay.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: orchestrator
spec:
  template:
    spec:
      containers:
        - name: orchestrator
          env:
            - name: EXS2D_ORCHESTRATOR_CELL_ID
              value: pro630_lab
            - name: EXS2D_ORCHESTRATOR_CELL_SIMULATED
              value: "false"
