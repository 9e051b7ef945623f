# The shared folder of the shard and merge jobs (docs/cluster.md
# "Kubernetes"): one volume that every node mounts read-write at /data, so
# the merge sees every shard's folder.  Choose a storage class of your
# cluster that offers ReadWriteMany (NFS, CephFS, a cloud file store).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: synthpipe-data
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs
  resources:
    requests:
      storage: 50Gi
