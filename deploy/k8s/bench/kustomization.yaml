# The ExS2D benchmark on the cluster (issue 18 point 5; docs/deployment.md "Benchmark on Kubernetes"): an
# Indexed Job whose pods each run one shard of the episodes, then a Job that merges the shards into the
# report one run would have written (exs2d_bench --merge, tools/bench/merge.h).
#
#   kubectl create namespace exs2d-bench
#   kubectl apply -k deploy/k8s/bench     # PVC, NetworkPolicy, the Indexed Job bench-shards, the Job bench-merge
#   kubectl -n exs2d-bench wait --for=condition=complete job/bench-merge --timeout=12h
#   kubectl -n exs2d-bench logs job/bench-merge    # the merged table; files in /results/merged on the volume
#
# Each pod runs the whole stack itself (the five services as native sidecar containers on the pod's
# loopback, plaintext, unreachable from outside the pod) and exs2d_bench against it, so shards scale with
# pods: the deployed orchestrator (one replica, SQLite) and the single arm gateway StatefulSet would be the
# bottleneck of a cluster-wide run, and a benchmark must not drive the lab's arms. Shard i runs seeds
# SEED_START + i * EPISODES_PER_SHARD .. + EPISODES_PER_SHARD - 1 (i = JOB_COMPLETION_INDEX) and writes
# /results/shard-<i>/{episodes.jsonl,summary.json,report.md,rounds_chart.png} on a ReadWriteMany volume.
#
# Rendered and checked by deploy/check-manifests (./exs2d test), like the overlays.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: exs2d-bench

labels:
  - pairs:
      app.kubernetes.io/part-of: exs2d
      app.kubernetes.io/component: bench
    includeSelectors: false

resources:
  - results-pvc.yaml
  - network-policy.yaml
  - bench-job.yaml
  - merge-job.yaml

# The shard plan: 8 pods x 25 seeds = seeds 3000..3199 of the four families and three main modes (2400
# episodes). Change all three values together (completions = parallelism = SHARDS in bench-job.yaml).
configMapGenerator:
  - name: bench-plan
    literals:
      - SEED_START=3000
      - EPISODES_PER_SHARD=25
      - SHARDS=8
      - BENCH_FLAGS=--split=eval --modes=sequential,dual_paper_greedy,dual_optimal --concurrency=2 --grounder=classical

images:
  - name: exs2d
    newName: exs2d
    newTag: latest
