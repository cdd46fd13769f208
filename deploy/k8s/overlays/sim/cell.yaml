# The orchestrator's cell is the simulated one (many independent worlds, no hardware lock).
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
              value: sim_default
            - name: EXS2D_ORCHESTRATOR_CELL_SIMULATED
              value: "true"
