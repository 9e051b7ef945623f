# The merge of the shards of shards-job.yaml (docs/cluster.md "Kubernetes"):
#   synthpipe merge --out DATA/NAME DATA/NAME.shards/0 ... DATA/NAME.shards/(SHARDS-1)
# Apply it once job/synthpipe-shards is complete (Kubernetes has no
# dependencies between Jobs):
#   kubectl wait --for=condition=complete --timeout=24h job/synthpipe-shards
#   kubectl apply -f scripts/kubernetes/merge-job.yaml
# NAME, DATA and SHARDS must be those of shards-job.yaml.  Exit status 3: the
# dataset is finished but some frames failed (listed in DATA/NAME/dataset.json).
apiVersion: batch/v1
kind: Job
metadata:
  name: synthpipe-merge
  labels:
    app.kubernetes.io/name: synthpipe
spec:
  backoffLimit: 2
  template:
    metadata:
      labels:
        app.kubernetes.io/name: synthpipe
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: synthpipe:0.1.0
          command:
            - bash
            - -c
            - |
              set -u
              dirs=()
              for ((i = 0; i < SHARDS; i++)); do
                  dirs+=("$DATA/$NAME.shards/$i")
              done
              exec synthpipe merge --out "$DATA/$NAME" "${dirs[@]}" --quiet
          env:
            - name: NAME
              value: default
            - name: DATA
              value: /data
            - name: SHARDS
              value: "4"
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: synthpipe-data
