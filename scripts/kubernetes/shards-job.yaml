# The shards of a synthpipe dataset as a Kubernetes Indexed Job
# (docs/cluster.md "Kubernetes"): the pod of completion index I runs
#   synthpipe run SCENARIO --db DB --out DATA/NAME.shards/I --shard I/SHARDS --threads CPUS
# in the image of scripts/container/Containerfile.  Then merge-job.yaml joins
# the shards into DATA/NAME.
#
# SHARDS must equal spec.completions (and the SHARDS of merge-job.yaml); the
# render threads are the container's CPU limit.  A pod that fails or is
# evicted is replaced by one with the same index, which resumes its shard
# (finished frames are kept).  Exit status 3 of `synthpipe run` (the shard is
# finished but some frames failed, recorded in its dataset.json) counts as
# success here, so that the merge can run; the merge then exits 3.
apiVersion: batch/v1
kind: Job
metadata:
  name: synthpipe-shards
  labels:
    app.kubernetes.io/name: synthpipe
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 8
  template:
    metadata:
      labels:
        app.kubernetes.io/name: synthpipe
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: synthpipe:0.1.0
          command:
            - bash
            - -c
            - |
              set -u
              i=$JOB_COMPLETION_INDEX
              rc=0
              synthpipe run "$SCENARIO" --db "$DB" --out "$DATA/$NAME.shards/$i" \
                  --shard "$i/$SHARDS" --threads "$THREADS" --quiet || rc=$?
              if [ "$rc" -eq 3 ]; then
                  echo "shard $i/$SHARDS: finished with failed frames (see $DATA/$NAME.shards/$i/dataset.json)" >&2
                  exit 0
              fi
              exit "$rc"
          env:
            - name: NAME
              value: default
            - name: SCENARIO
              value: /opt/synthpipe/scenarios/default.xml
            - name: DB
              value: /opt/synthpipe/materials_db
            - name: DATA
              value: /data
            - name: SHARDS
              value: "4"
            - name: THREADS
              valueFrom:
                resourceFieldRef:
                  containerName: shard
                  resource: limits.cpu
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              cpu: "2"
              memory: 4Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: synthpipe-data
