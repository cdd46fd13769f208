# A hardware cell runs one task at a time; the orchestrator authenticates to the arm gateway and requires a
# token from its own clients.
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
            - name: EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/client-token
            - name: EXS2D_ORCHESTRATOR_SERVER_AUTH_TOKEN_FILE
              value: /etc/exs2d/secrets/tokens/tokens
          volumeMounts:
            - name: tokens
              mountPath: /etc/exs2d/secrets/tokens
              readOnly: true
      volumes:
        - name: tokens
          secret:
            secretName: exs2d-tokens
