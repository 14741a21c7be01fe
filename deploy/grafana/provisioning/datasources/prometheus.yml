# Grafana datasource: the compose file's Prometheus. The dashboard refers to it by uid.
apiVersion: 1
datasources:
  - name: Prometheus
    uid: prometheus
    type: prometheus
    access: proxy
    url: http://prometheus:9090
    isDefault: true
    editable: false
    jsonData:
      timeInterval: 5s  # the scrape interval of deploy/prometheus/prometheus.yml
