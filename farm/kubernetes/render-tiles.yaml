# render-tiles.yaml - render scenes/chessboard.toml as 16 tiles with a Kubernetes
# Indexed Job: pod K gets JOB_COMPLETION_INDEX=K, which `--tile auto/16` reads.
#
# Needs: an image with rt and the scenes (set `image:` below; here rt is on PATH and
# the project is in /work), and a ReadWriteMany volume claim "rt-farm-out" that every
# pod mounts at /out (each pod writes only its own tile, /out/tile-KK.exr).
#
#   kubectl apply -f farm/kubernetes/render-tiles.yaml
#   kubectl wait --for=condition=complete --timeout=1h job/rt-tiles
# Then merge, anywhere the volume is mounted (e.g. a pod of the same image):
#   rt merge /out/tile-*.exr -o /out/chessboard.png
# rt merge refuses (exit 3 or 4, writes nothing) if a tile is missing, duplicated,
# from another render or truncated. Clean up with: kubectl delete job rt-tiles
apiVersion: batch/v1
kind: Job
metadata:
  name: rt-tiles
spec:
  completionMode: Indexed
  completions: 16             # the tile count: keep equal to N in --tile auto/N
  parallelism: 4              # pods at once
  backoffLimitPerIndex: 2     # retries of one tile (Kubernetes 1.29+; else use backoffLimit)
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: rt
          image: registry.example.com/rt:latest
          workingDir: /work
          command: ["rt", "render", "scenes/chessboard.toml", "--tile", "auto/16",
                    "-o", "/out/tile-##.exr", "--threads", "2", "--quiet"]
          resources:
            requests:
              cpu: "2"        # keep equal to --threads
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 2Gi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: rt-farm-out
---
# The shared volume the tiles are written to (any ReadWriteMany storage class).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rt-farm-out
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
