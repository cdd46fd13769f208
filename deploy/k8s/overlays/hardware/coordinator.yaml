# The coordinator plans on the same cell file as the arm gateway.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: coordinator
spec:
  template:
    spec:
      containers:
        - name: coordinator
          env:
            - name: EXS2D_COORDINATOR_CELL
              value: /etc/exs2d/cells/pro630_lab.yaml
