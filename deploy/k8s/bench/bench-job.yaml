# One shard of the benchmark per pod (kustomization.yaml says why each pod runs its own stack). Indexed:
# Kubernetes sets JOB_COMPLETION_INDEX (0 .. SHARDS-1) in every pod; the bench container turns it into its
# seed range. The five services are native sidecars (init containers with restartPolicy Always, Kubernetes
# >= 1.29): each starts once the previous one's startup probe passes, the bench container starts after all
# five, and the pod completes when the bench exits. They listen on 127.0.0.1 with the image's sample
# configs (plaintext, loopback targets, as tools/stack.sh runs them); the probes are exec probes on loopback
# because the kubelet's own probes dial the pod IP.
apiVersion: batch/v1
kind: Job
metadata:
  name: bench-shards
spec:
  completionMode: Indexed
  completions: 8     # = SHARDS in kustomization.yaml
  parallelism: 8
  backoffLimitPerIndex: 1   # a failed shard is retried once on its own; the others keep their results
  maxFailedIndexes: 2
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: exs2d-bench-shard
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001   # the results volume is group-writable
        seccompProfile:
          type: RuntimeDefault
      initContainers:
        - name: arm-gateway
          image: exs2d
          args: ["arm_gateway"]
          restartPolicy: Always
          env:
            - name: EXS2D_ARM_GATEWAY_SERVER_HOST
              value: 127.0.0.1
          startupProbe:
            exec:
              command: ["exs2d_health_probe", "--addr=127.0.0.1:50054", "--timeout_s=3"]
            periodSeconds: 2
            failureThreshold: 60
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
        - name: coordinator
          image: exs2d
          args: ["coordinator"]
          restartPolicy: Always
          env:
            - name: EXS2D_COORDINATOR_SERVER_HOST
              value: 127.0.0.1
          startupProbe:
            exec:
              command: ["exs2d_health_probe", "--addr=127.0.0.1:50051", "--timeout_s=3"]
            periodSeconds: 2
            failureThreshold: 60
          resources:
            requests:
              cpu: 250m
              memory: 256Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
        - name: grounding
          image: exs2d
          args: ["grounding"]
          restartPolicy: Always
          env:
            - name: EXS2D_GROUNDING_SERVER_HOST
              value: 127.0.0.1
          startupProbe:
            exec:
              command: ["exs2d_health_probe", "--addr=127.0.0.1:50052", "--timeout_s=3"]
            periodSeconds: 2
            failureThreshold: 60
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
        - name: subtask-generator
          image: exs2d
          args: ["subtask_generator"]
          restartPolicy: Always
          env:
            - name: EXS2D_SUBTASK_GENERATOR_SERVER_HOST
              value: 127.0.0.1
          startupProbe:
            exec:
              command: ["exs2d_health_probe", "--addr=127.0.0.1:50053", "--timeout_s=3"]
            periodSeconds: 2
            failureThreshold: 60
          resources:
            requests:
              cpu: 100m
              memory: 128Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
        - name: orchestrator
          image: exs2d
          args: ["orchestrator"]
          restartPolicy: Always
          env:
            - name: EXS2D_ORCHESTRATOR_SERVER_HOST
              value: 127.0.0.1
            - name: EXS2D_ORCHESTRATOR_STORE_PATH
              value: /data/tasks.db
          startupProbe:
            exec:
              command: ["exs2d_health_probe", "--addr=127.0.0.1:50050", "--timeout_s=3"]
            periodSeconds: 2
            failureThreshold: 60
          resources:
            requests:
              cpu: 250m
              memory: 256Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
            - name: data
              mountPath: /data
      containers:
        - name: bench
          image: exs2d
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              i="${JOB_COMPLETION_INDEX}"
              start=$((SEED_START + i * EPISODES_PER_SHARD))
              out="/results/shard-$(printf '%03d' "$i")"
              # Exit code 0 whatever the verdicts (exs2d_bench): a shard fails only when it could not run.
              exec exs2d_bench --address=127.0.0.1:50050 --seed_start="$start" --episodes="$EPISODES_PER_SHARD" \
                $BENCH_FLAGS --out="$out" \
                --command="deploy/k8s/bench shard $i of $SHARDS: exs2d_bench --seed_start=$start --episodes=$EPISODES_PER_SHARD $BENCH_FLAGS"
          envFrom:
            - configMapRef:
                name: bench-plan
          resources:
            requests:
              cpu: 500m
              memory: 256Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: results
              mountPath: /results
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: bench-results
        - name: data
          emptyDir: {}
        - name: tmp
          emptyDir: {}
