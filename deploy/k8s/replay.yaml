# Replay: its replicas are the shards of replay (`replicas` in kustomization.yaml): each pod
# claims a shard slot in Redis and keeps its games under MUZERO_REDIS_PREFIX-shardI (slot 0
# under the prefix itself); a restarted container takes its slot back at once, a replacement
# pod (a new name) adopts its predecessor's once that lease expires (10 s). The learner and the
# actors, given MUZERO_REDIS_URL (config.yaml), find the shards in Redis. The Service is
# headless: `replay` resolves to every pod (DNS discovery of each shard's metrics; the plain
# address in MUZERO_REPLAY_ADDRESS reaches one of them). Its health is NOT_SERVING while Redis
# is away: that takes it out of the Service (readiness) without restarting it (liveness only
# asks that it listens).
apiVersion: v1
kind: Service
metadata:
  name: replay
  labels:
    app.kubernetes.io/name: replay
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: replay
  ports:
  - name: grpc
    port: 50051
    targetPort: grpc
  - name: metrics
    port: 9101
    targetPort: metrics
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: replay
  labels:
    app.kubernetes.io/name: replay
spec:
  strategy:
    type: Recreate
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: replay
  template:
    metadata:
      labels:
        app.kubernetes.io/name: replay
      annotations:
        prometheus.io/scrape: 'true'
        prometheus.io/port: '9101'
    spec:
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
      - name: replay
        image: muzero-ssl-search:latest
        imagePullPolicy: IfNotPresent
        args: [replay]
        envFrom:
        - configMapRef:
            name: muzero-config
        env:
        - name: MUZERO_GRPC_PORT
          value: '50051'
        - name: MUZERO_METRICS_PORT
          value: '9101'
        - name: MUZERO_TOKEN
          valueFrom:
            secretKeyRef:
              name: muzero-token
              key: token
              optional: true
        ports:
        - name: grpc
          containerPort: 50051
        - name: metrics
          containerPort: 9101
        startupProbe:
          grpc:
            port: 50051
          periodSeconds: 5
          timeoutSeconds: 5
          failureThreshold: 60
        readinessProbe:
          grpc:
            port: 50051
          periodSeconds: 10
          timeoutSeconds: 5
        livenessProbe:
          tcpSocket:
            port: grpc
          periodSeconds: 20
          failureThreshold: 3
        resources:
          requests:
            cpu: '1'
            memory: 1Gi
          limits:
            memory: 4Gi
        securityContext:
          allowPrivilegeEscalation: false
          readOnlyRootFilesystem: true
          capabilities:
            drop: [ALL]
        volumeMounts:
        - name: tmp
          mountPath: /tmp
      volumes:
      - name: tmp
        emptyDir: {}
