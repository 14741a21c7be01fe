# Reanalyze: refreshes stored games' targets. Headless Service: one DNS record a pod.
apiVersion: v1
kind: Service
metadata:
  name: reanalyze
  labels:
    app.kubernetes.io/name: reanalyze
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: reanalyze
  ports:
  - name: grpc
    port: 50055
    targetPort: grpc
  - name: metrics
    port: 9105
    targetPort: metrics
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: reanalyze
  labels:
    app.kubernetes.io/name: reanalyze
spec:
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: reanalyze
  template:
    metadata:
      labels:
        app.kubernetes.io/name: reanalyze
      annotations:
        prometheus.io/scrape: 'true'
        prometheus.io/port: '9105'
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
      - name: reanalyze
        image: muzero-ssl-search:latest
        imagePullPolicy: IfNotPresent
        args: [reanalyze]
        envFrom:
        - configMapRef:
            name: muzero-config
        env:
        - name: MUZERO_GRPC_PORT
          value: '50055'
        - name: MUZERO_METRICS_PORT
          value: '9105'
        - name: MUZERO_TOKEN
          valueFrom:
            secretKeyRef:
              name: muzero-token
              key: token
              optional: true
        ports:
        - name: grpc
          containerPort: 50055
        - name: metrics
          containerPort: 9105
        startupProbe:
          grpc:
            port: 50055
          periodSeconds: 5
          timeoutSeconds: 5
          failureThreshold: 60
        readinessProbe:
          grpc:
            port: 50055
          periodSeconds: 10
          timeoutSeconds: 5
        livenessProbe:
          grpc:
            port: 50055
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
      volumes:
      - name: tmp
        emptyDir: {}
