# Table 1 as a Kubernetes Indexed Job: pod K of N (JOB_COMPLETION_INDEX, from 0) runs
# `asmc table1 --shard K/N` and writes /shards/shard-K.jsonl on a shared volume; the merge Job
# (table1-merge-job.yaml) reads them all once this Job is complete:
#
#   kubectl apply -f scripts/k8s/table1-indexed-job.yaml          # the PVC and the shards
#   kubectl wait --for=condition=complete job/asmc-table1 --timeout=30m
#   kubectl apply -f scripts/k8s/table1-merge-job.yaml            # the merge
#   kubectl wait --for=condition=complete job/asmc-table1-merge && kubectl logs job/asmc-table1-merge > table1.md
#
# The image holds the release binary (`cargo build --release --bin asmc` copied to
# /usr/local/bin/asmc; any Debian-based image). Keep `completions` and SHARDS equal: N.
# Every pod must get the same arguments, or the merge refuses the foreign shards.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: asmc-shards
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: asmc-table1
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: asmc:latest
          env:
            - name: SHARDS
              value: "8"
            - name: TABLE1_ARGS
              value: "--seeds 5"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              asmc table1 $TABLE1_ARGS --jobs 1 --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              > "/shards/shard-$JOB_COMPLETION_INDEX.jsonl.tmp" &&
              mv "/shards/shard-$JOB_COMPLETION_INDEX.jsonl.tmp" "/shards/shard-$JOB_COMPLETION_INDEX.jsonl"
          resources:
            requests:
              cpu: "1"
          volumeMounts:
            - name: shards
              mountPath: /shards
      volumes:
        - name: shards
          persistentVolumeClaim:
            claimName: asmc-shards
