# Grafana loads the dashboards in this folder (the compose file mounts deploy/grafana/dashboards/
# files there) and keeps them as the files say.
apiVersion: 1
providers:
  - name: muzero
    folder: MuZero
    type: file
    disableDeletion: true
    allowUiUpdates: false
    updateIntervalSeconds: 60
    options:
      path: /etc/grafana/dashboards
