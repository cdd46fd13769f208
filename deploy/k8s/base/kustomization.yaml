# ExS2D on Kubernetes (docs/architecture.md §8): the five services for one cell. Render an overlay, not the base:
#   kubectl kustomize deploy/k8s/overlays/sim        # simulated cell
#   kubectl kustomize deploy/k8s/overlays/hardware   # the two Pro 630 arms
#   kubectl apply -k deploy/k8s/overlays/sim
#
# config/ and cells/ are copies of services/*/config.yaml and deploy/cells/*.yaml (kustomize reads only files
# under its own root); deploy/k8s/sync-configs refreshes them and deploy/check-manifests fails when they
# drift. Settings that differ per environment are environment variables in the workloads and overlays.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization

labels:
  - pairs:
      app.kubernetes.io/part-of: exs2d
    includeSelectors: false

resources:
  - orchestrator.yaml
  - coordinator.yaml
  - grounding.yaml
  - subtask-generator.yaml
  - arm-gateway.yaml
  - tls.yaml              # cert-manager: CA, one Certificate per service (mutual TLS)
  - network-policy.yaml   # default-deny ingress; only the orchestrator reaches the inner services
  - metrics-services.yaml # headless Services on the /metrics ports (deploy/k8s/monitoring scrapes them by DNS)

configMapGenerator:
  # One file per service; the entrypoint reads $EXS2D_CONFIG_DIR/<service>.yaml.
  - name: exs2d-config
    files:
      - config/orchestrator.yaml
      - config/coordinator.yaml
      - config/grounding.yaml
      - config/subtask_generator.yaml
      - config/arm_gateway.yaml
  # Cell geometry (docs/architecture.md §4); the URDF they name (../robots/pro630.urdf) ships in the image.
  - name: exs2d-cells
    files:
      - cells/sim_default.yaml
      - cells/pro630_lab.yaml

secretGenerator:
  # PLACEHOLDERS: every file under secrets/ holds clearly fake values so that the manifests render in CI.
  # Replace them before a real deployment (docs/deployment.md, "Secrets"), never commit real ones.
  # exs2d-tokens: api-tokens = the bearer tokens the orchestrator accepts from its clients (one per line);
  # internal-token = the token the orchestrator presents to the four inner services, which accept only it;
  # metrics-token = the token every /metrics port (and the orchestrator's console) requires, which the
  # monitoring Prometheus presents (deploy/k8s/monitoring: the same value in its exs2d-metrics-token Secret).
  # The servers refuse to start on these placeholders: create the real Secret (docs/deployment.md, "Security").
  - name: exs2d-tokens
    files:
      - api-tokens=secrets/tokens.placeholder
      - internal-token=secrets/client-token.placeholder
      - metrics-token=secrets/metrics-token.placeholder
  - name: exs2d-vlm
    files:
      - api-key=secrets/vlm-api-key.placeholder

images:
  - name: exs2d
    newName: exs2d
    newTag: latest
