# Actors: stateless self-play. `replicas` is the scaling knob (kustomization.yaml's
# `replicas`, or kubectl scale). The headless Service gives Prometheus one DNS record a pod.
apiVersion: v1
kind: Service
metadata:
  name: actor
  labels:
    app.kubernetes.io/name: actor
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: actor
  ports:
  - name: grpc
    port: 50054
    targetPort: grpc
  - name: metrics
    port: 9104
    targetPort: metrics
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: actor
  labels:
    app.kubernetes.io/name: actor
spec:
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 50%
      maxSurge: 0
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: actor
  template:
    metadata:
      labels:
        app.kubernetes.io/name: actor
      annotations:
        prometheus.io/scrape: 'true'
        prometheus.io/port: '9104'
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
      - name: actor
        image: muzero-ssl-search:latest
        imagePullPolicy: IfNotPresent
        args: [actor]
        envFrom:
        - configMapRef:
            name: muzero-config
        env:
        - name: MUZERO_GRPC_PORT
          value: '50054'
        - name: MUZERO_METRICS_PORT
          value: '9104'
        - name: MUZERO_TOKEN
          valueFrom:
            secretKeyRef:
              name: muzero-token
              key: token
              optional: true
        ports:
        - name: grpc
          containerPort: 50054
        - name: metrics
          containerPort: 9104
        startupProbe:
          grpc:
            port: 50054
          periodSeconds: 5
          timeoutSeconds: 5
          failureThreshold: 60
        readinessProbe:
          grpc:
            port: 50054
          periodSeconds: 10
          timeoutSeconds: 5
        livenessProbe:
          grpc:
            port: 50054
          periodSeconds: 20
          timeoutSeconds: 5
          failureThreshold: 3
        resources:
          requests:
            cpu: '1'
            memory: 1Gi
          limits:
            memory: 2Gi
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
