# Learner: checkpoints on its own volume; a restarted pod resumes from the newest one.
apiVersion: v1
kind: Service
metadata:
  name: learner
  labels:
    app.kubernetes.io/name: learner
spec:
  selector:
    app.kubernetes.io/name: learner
  ports:
  - name: grpc
    port: 50052
    targetPort: grpc
  - name: metrics
    port: 9102
    targetPort: metrics
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: learner
  labels:
    app.kubernetes.io/name: learner
spec:
  serviceName: learner
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: learner
  template:
    metadata:
      labels:
        app.kubernetes.io/name: learner
      annotations:
        prometheus.io/scrape: 'true'
        prometheus.io/port: '9102'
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
      - name: learner
        image: muzero-ssl:latest
        imagePullPolicy: IfNotPresent
        args: [learner]
        envFrom:
        - configMapRef:
            name: muzero-config
        env:
        - name: MUZERO_GRPC_PORT
          value: '50052'
        - name: MUZERO_METRICS_PORT
          value: '9102'
        - name: MUZERO_TOKEN
          valueFrom:
            secretKeyRef:
              name: muzero-token
              key: token
              optional: true
        ports:
        - name: grpc
          containerPort: 50052
        - name: metrics
          containerPort: 9102
        startupProbe:
          grpc:
            port: 50052
          periodSeconds: 5
          timeoutSeconds: 5
          failureThreshold: 60
        readinessProbe:
          grpc:
            port: 50052
          periodSeconds: 10
          timeoutSeconds: 5
        # liveness asks the weights service, not the whole server: a learner whose disk is full
        # reports NOT_SERVING overall (readiness, alerts) but trains and serves weights, and a
        # restart would not give it disk space
        livenessProbe:
          grpc:
            port: 50052
            service: muzero.v1.Parameters
          periodSeconds: 20
          timeoutSeconds: 5
          failureThreshold: 3
        resources:
          requests:
            cpu: '2'
            memory: 2Gi
          limits:
            memory: 8Gi
        securityContext:
          allowPrivilegeEscalation: false
          readOnlyRootFilesystem: true
          capabilities:
            drop: [ALL]
        volumeMounts:
        - name: tmp
          mountPath: /tmp
        - name: checkpoints
          mountPath: /data/checkpoints
      volumes:
      - name: tmp
        emptyDir: {}
  volumeClaimTemplates:
  - metadata:
      name: checkpoints
    spec:
      accessModes: [ReadWriteOnce]
      resources:
        requests:
          storage: 5Gi
