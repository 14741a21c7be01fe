# Prometheus for the MuZero services. Every job finds its targets through DNS on the service's
# name: under docker compose a scaled service's name resolves to every replica's address, under
# Swarm too with `endpoint_mode: dnsrr` (see docker-compose.yml), and in Kubernetes the same names
# are the Services of deploy/k8s/ (the actor's, reanalyze's and replay's are headless: one record
# a pod). So `--scale replay=2` is scraped as two replay targets, one per shard, each with its
# muzero_replay_shard_slot.
# Metrics ports are the services' defaults (MUZERO_METRICS_PORT).
global:
  scrape_interval: 5s
  scrape_timeout: 4s
  evaluation_interval: 15s
  external_labels:
    system: muzero

rule_files:
  - alerts.yml

scrape_configs:
  - job_name: replay
    dns_sd_configs:
      - names: [replay]
        type: A
        port: 9101
        refresh_interval: 15s

  - job_name: learner
    dns_sd_configs:
      - names: [learner]
        type: A
        port: 9102
        refresh_interval: 15s

  - job_name: evaluator
    dns_sd_configs:
      - names: [evaluator]
        type: A
        port: 9103
        refresh_interval: 15s

  - job_name: actor
    dns_sd_configs:
      - names: [actor]
        type: A
        port: 9104
        refresh_interval: 15s

  - job_name: reanalyze
    dns_sd_configs:
      - names: [reanalyze]
        type: A
        port: 9105
        refresh_interval: 15s

  - job_name: prometheus
    static_configs:
      - targets: ["localhost:9090"]
