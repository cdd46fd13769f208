# Simulated cell (MuJoCo arm gateway, deploy/cells/sim_default.yaml) in namespace exs2d-sim.
#   kubectl create namespace exs2d-sim
#   kubectl apply -k deploy/k8s/overlays/sim
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: exs2d-sim

resources:
  - ../../base

patches:
  - path: cell.yaml

images:
  - name: exs2d
    newName: exs2d
    newTag: latest
