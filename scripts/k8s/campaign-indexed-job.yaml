# Any sharded campaign (table1, verify, falsify) as a Kubernetes Indexed Job: pod K of N
# (JOB_COMPLETION_INDEX, from 0) runs shard K/N of CAMPAIGN with ARGS and writes
# /shards/<CAMPAIGN>/shard-K.jsonl on a shared volume; campaign-merge-job.yaml merges them once
# this Job is complete:
#
#   kubectl apply -f scripts/k8s/campaign-indexed-job.yaml
#   kubectl wait --for=condition=complete job/asmc-campaign --timeout=60m
#   kubectl apply -f scripts/k8s/campaign-merge-job.yaml
#   kubectl wait --for=condition=complete job/asmc-campaign-merge && kubectl logs job/asmc-campaign-merge
#
# The image holds the release binaries as /usr/local/bin/asmc (`cargo build --release --bin
# asmc`) and /usr/local/bin/asmc-campaign (`cargo build --release -p asmc-verify --example
# campaign`, target/release/examples/campaign). Keep `completions` and SHARDS equal (N), and
# CAMPAIGN equal in both Jobs. Every pod must get the same ARGS, or the merge refuses the
# foreign shards. It uses the PVC asmc-shards of table1-indexed-job.yaml (apply that file's
# PersistentVolumeClaim first if it does not exist yet).
apiVersion: batch/v1
kind: Job
metadata:
  name: asmc-campaign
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
            - name: CAMPAIGN
              value: "verify"
            - name: ARGS
              value: "--cases 2000 --seed 20261212"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              mkdir -p "/shards/$CAMPAIGN" &&
              out="/shards/$CAMPAIGN/shard-$JOB_COMPLETION_INDEX.jsonl" &&
              case "$CAMPAIGN" in
              table1) asmc table1 $ARGS --jobs 1 --shard "$JOB_COMPLETION_INDEX/$SHARDS" > "$out.tmp" ;;
              verify|falsify) asmc-campaign "$CAMPAIGN" $ARGS --threads 1 --shard "$JOB_COMPLETION_INDEX/$SHARDS" > "$out.tmp" ;;
              *) echo "CAMPAIGN=$CAMPAIGN: must be table1, verify or falsify" >&2; exit 2 ;;
              esac &&
              mv "$out.tmp" "$out"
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
