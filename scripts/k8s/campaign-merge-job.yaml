# The merge of campaign-indexed-job.yaml's shards: apply after `kubectl wait
# --for=condition=complete job/asmc-campaign` (Kubernetes has no dependency between Jobs; a
# workflow engine such as Argo can express it), with the same CAMPAIGN. It writes the unsharded
# run's output, byte for byte, to /shards/<CAMPAIGN>/ (table1.json; verify.jsonl or
# falsify.jsonl: one line per item, then the summary) and prints the table or the summary
# line; it fails, naming the file and line, if a shard is missing, given twice or of another
# campaign.
apiVersion: batch/v1
kind: Job
metadata:
  name: asmc-campaign-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: asmc:latest
          env:
            - name: CAMPAIGN
              value: "verify"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              d="/shards/$CAMPAIGN" &&
              case "$CAMPAIGN" in
              table1) asmc table1 --merge "$d"/shard-*.jsonl --format json > "$d/table1.json" &&
                asmc table1 --merge "$d"/shard-*.jsonl ;;
              verify|falsify) asmc-campaign "$CAMPAIGN" --merge "$d"/shard-*.jsonl > "$d/$CAMPAIGN.jsonl" &&
                tail -n 1 "$d/$CAMPAIGN.jsonl" ;;
              *) echo "CAMPAIGN=$CAMPAIGN: must be table1, verify or falsify" >&2; exit 2 ;;
              esac
          volumeMounts:
            - name: shards
              mountPath: /shards
      volumes:
        - name: shards
          persistentVolumeClaim:
            claimName: asmc-shards
