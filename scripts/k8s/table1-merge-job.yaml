# The merge of table1-indexed-job.yaml's shards: apply after `kubectl wait --for=condition=complete job/asmc-table1` (Kubernetes has
# no dependency between Jobs; a workflow engine such as Argo can express it). It prints the
# Markdown table (byte-identical to the unsharded run but for the summary's "merged from N
# shards") and writes /shards/table1.json; it fails, naming the shard, if one is missing,
# given twice or of another campaign.
apiVersion: batch/v1
kind: Job
metadata:
  name: asmc-table1-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: asmc:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              asmc table1 --merge /shards/shard-*.jsonl --format json > /shards/table1.json &&
              asmc table1 --merge /shards/shard-*.jsonl
          volumeMounts:
            - name: shards
              mountPath: /shards
      volumes:
        - name: shards
          persistentVolumeClaim:
            claimName: asmc-shards
