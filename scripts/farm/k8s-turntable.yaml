# Example: a 1200-frame turntable as a Kubernetes Indexed Job of 16 completions, each one
# slice, all writing into one ReadWriteMany volume. It assumes an image holding speculum
# (on PATH) and this repository's scripts/ and scenes/ under /speculum; the image name and
# the claim name are placeholders. Run: kubectl apply -f scripts/farm/k8s-turntable.yaml
#
# A pod that fails is retried (backoffLimit) and skips the frames already written;
# deleting and re-applying the Job resumes the same way.
apiVersion: batch/v1
kind: Job
metadata:
  name: speculum-turntable
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 48
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: registry.example.com/speculum:latest
          workingDir: /speculum
          # Kubernetes sets JOB_COMPLETION_INDEX (0..15) in each pod of an Indexed Job.
          command: ["sh", "-c"]
          args:
            - >-
              exec scripts/farm/render-slice.sh "$JOB_COMPLETION_INDEX" 16 1200 /frames
              --threads 4 --size 1920x1080 scenes/glass.toml
          resources:
            requests: { cpu: "4", memory: 2Gi }
            limits: { cpu: "4", memory: 4Gi }
          volumeMounts:
            - { name: frames, mountPath: /frames }
      volumes:
        - name: frames
          persistentVolumeClaim:
            claimName: speculum-frames
