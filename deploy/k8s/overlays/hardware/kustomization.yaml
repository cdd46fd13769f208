# The lab cell: two Elephant Robotics Pro 630 arms (deploy/cells/pro630_lab.yaml) in namespace exs2d-lab.
# Differs from the sim overlay only in configuration: arm gateway backend, cell file, controller addresses.
# Mutual TLS between all services, bearer tokens on every service and the NetworkPolicy come from the base
# (motion commands only from the orchestrator, docs/architecture.md §9). Create the real exs2d-tokens Secret
# first: the servers refuse the placeholders (docs/deployment.md, "Security").
#   kubectl create namespace exs2d-lab
#   kubectl apply -k deploy/k8s/overlays/hardware
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: exs2d-lab

resources:
  - ../../base

patches:
  - path: arm-gateway.yaml
  - path: coordinator.yaml
  - path: orchestrator.yaml

images:
  - name: exs2d
    newName: exs2d
    newTag: latest
