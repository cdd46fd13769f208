# Where every shard writes its folder and the merge Job reads them. ReadWriteMany: the shards' pods run on
# several nodes at once (NFS, CephFS, EFS, Filestore...); set storageClassName in a patch for your cluster.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: bench-results
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 2Gi
