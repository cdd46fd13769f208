# The merge step: waits until every shard has written its summary.json (SHARDS of them, at most
# activeDeadlineSeconds), then `exs2d_bench --merge` writes /results/merged/{episodes.jsonl,summary.json,
# report.md,rounds_chart.png}: the report one run over every shard's episodes would have written. It refuses
# shards of different configurations or grounders and duplicate episodes, naming the folder
# (tools/bench/merge.h). Fetch the result with a pod that mounts bench-results, or from the volume itself.
apiVersion: batch/v1
kind: Job
metadata:
  name: bench-merge
spec:
  backoffLimit: 0
  activeDeadlineSeconds: 43200
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: exs2d-bench-merge
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: merge
          image: exs2d
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              until [ "$(ls /results/shard-*/summary.json 2>/dev/null | wc -l)" -ge "$SHARDS" ]; do sleep 30; done
              dirs="$(ls -d /results/shard-* | paste -sd, -)"
              exec exs2d_bench --merge="$dirs" --out=/results/merged \
                --command="deploy/k8s/bench merge: exs2d_bench --merge=$dirs --out=/results/merged"
          envFrom:
            - configMapRef:
                name: bench-plan
          resources:
            requests:
              cpu: 100m
              memory: 256Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: bench-results
