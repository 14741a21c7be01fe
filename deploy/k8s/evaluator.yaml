# Evaluator: greedy episodes with the newest weights; eval.csv on its own volume.
apiVersion: v1
kind: Service
metadata:
  name: evaluator
  labels:
    app.kubernetes.io/name: evaluator
spec:
  selector:
    app.kubernetes.io/name: evaluator
  ports:
  - name: grpc
    port: 50053
    targetPort: grpc
  - name: metrics
    port: 9103
    targetPort: metrics
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: evaluator
  labels:
    app.kubernetes.io/name: evaluator
spec:
  serviceName: evaluator
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: evaluator
  template:
    metadata:
      labels:
        app.kubernetes.io/name: evaluator
      annotations:
        prometheus.io/scrape: 'true'
        prometheus.io/port: '9103'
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
      - name: evaluator
        image: muzero-ssl-search:latest
        imagePullPolicy: IfNotPresent
        args: [evaluator]
        envFrom:
        - configMapRef:
            name: muzero-config
        env:
        - name: MUZERO_GRPC_PORT
          value: '50053'
        - name: MUZERO_METRICS_PORT
          value: '9103'
        - name: MUZERO_TOKEN
          valueFrom:
            secretKeyRef:
              name: muzero-token
              key: token
              optional: true
        ports:
        - name: grpc
          containerPort: 50053
        - name: metrics
          containerPort: 9103
        startupProbe:
          grpc:
            port: 50053
          periodSeconds: 5
          timeoutSeconds: 5
          failureThreshold: 60
        readinessProbe:
          grpc:
            port: 50053
          periodSeconds: 10
          timeoutSeconds: 5
        livenessProbe:
          grpc:
            port: 50053
          periodSeconds: 20
          timeoutSeconds: 5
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
        - name: evaluation
          mountPath: /data/out
      volumes:
      - name: tmp
        emptyDir: {}
  volumeClaimTemplates:
  - metadata:
      name: evaluation
    spec:
      accessModes: [ReadWriteOnce]
      resources:
        requests:
          storage: 1Gi
