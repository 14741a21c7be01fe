# The whole system as containers, with Prometheus and Grafana:
#
#   docker compose up --build --scale actor=8
#
# Replay scales by shards the same way: `--scale replay=2` runs two, each holding a slot of its
# own in Redis (its games under MUZERO_REDIS_PREFIX-shardI, slot 0 under the prefix itself); the
# actors push to one each, the learner samples across all, and a restarted replica takes its
# own slot, and games, back (services/shards/shard_registry.py; deploy/README.md, "Replay shards").
#
# Grafana: http://127.0.0.1:3000 (dashboard "MuZero", read-only without logging in; the admin
# password is GRAFANA_ADMIN_PASSWORD, or one generated at first start and printed to Grafana's
# log); Prometheus: http://127.0.0.1:9090.
# Without a registry: `muzero images` builds every image from Debian packages, then
#   eval "$(muzero images --print-env)" && docker compose up -d --no-build --scale actor=8 --scale grafana=0
# The preset and the paper's variant come from the environment (or a .env file beside this one):
#   MUZERO_PRESET=lunarlander MUZERO_SET="reconstruction_weight=1 consistency_weight=1" docker compose up
# Every MUZERO_* variable, Docker Swarm with this file, and Kubernetes: deploy/README.md.

# replay, actors, the evaluator and reanalysis run the image without PyTorch (they search with
# arrays; half the size to pull onto every node); the learner's adds it (deploy/Dockerfile)
x-muzero: &muzero
  image: ${MUZERO_SEARCH_IMAGE:-muzero-ssl-search:latest}
  build: &muzero-build
    context: .
    dockerfile: deploy/Dockerfile
    target: search
    args:
      BASE_IMAGE: ${MUZERO_BASE_IMAGE:-python:3.11-slim-bookworm}
  init: true
  restart: unless-stopped
  stop_grace_period: 60s
  deploy: &stateful-deploy
    placement:
      # Swarm: services with a named volume stay on the node that holds it
      constraints: ["${MUZERO_STATE_CONSTRAINT:-node.role == manager}"]

x-muzero-env: &muzero-env
  MUZERO_PRESET: ${MUZERO_PRESET:-cartpole}
  MUZERO_SET: ${MUZERO_SET:-}
  MUZERO_BIND: 0.0.0.0
  MUZERO_REPLAY_ADDRESS: replay:50051
  MUZERO_LEARNER_ADDRESS: learner:50052
  MUZERO_TOKEN: ${MUZERO_TOKEN:-}
  # every replay replica claims a shard slot in Redis; given the Redis URL and one replay
  # address, the learner and the actors find the shards there (so every service has the URL: one
  # with a password in it reaches every container)
  MUZERO_REDIS_URL: ${MUZERO_REDIS_URL:-redis://redis:6379/0}
  MUZERO_REDIS_PREFIX: ${MUZERO_REDIS_PREFIX:-muzero}

# a probe is a Python process: on a host whose cores the actors and the learner keep busy it can
# take well over 8 s to start and answer (every container of the 8-actor test stack went
# unhealthy with 8 s on a slow 2-core machine), so the timeout is generous; retries bound it
x-healthcheck: &healthcheck
  interval: 15s
  timeout: 30s
  retries: 4
  start_period: 180s

services:
  redis:
    image: ${REDIS_IMAGE:-redis:7.4-alpine}
    # every game is appended to the AOF on the named volume: a restart keeps them all. Protected
    # mode off, as the registry image's entry point does: Debian's redis-server refuses other
    # containers without it; only this stack's network reaches it (nothing is published)
    command: ["redis-server", "--appendonly", "yes", "--appendfsync", "everysec", "--save", "",
              "--dir", "/data", "--protected-mode", "no"]
    volumes:
      - redis-data:/data
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 10
    restart: unless-stopped
    deploy: *stateful-deploy

  replay:
    <<: *muzero
    command: ["replay"]
    environment:
      <<: *muzero-env
      MUZERO_GRPC_PORT: "50051"
      MUZERO_METRICS_PORT: "9101"
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "muzero", "health", "--address", "127.0.0.1:50051"]
    depends_on:
      redis:
        condition: service_healthy

  learner:
    <<: *muzero
    image: ${MUZERO_IMAGE:-muzero-ssl:latest}
    build:
      <<: *muzero-build
      target: learner
    command: ["learner"]
    environment:
      <<: *muzero-env
      MUZERO_GRPC_PORT: "50052"
      MUZERO_METRICS_PORT: "9102"
      MUZERO_CHECKPOINT_DIR: /data/checkpoints
      MUZERO_OUT: /data/out
    volumes:
      - checkpoints:/data/checkpoints
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "muzero", "health", "--address", "127.0.0.1:50052"]
    depends_on:
      replay:
        condition: service_healthy

  evaluator:
    <<: *muzero
    command: ["evaluator"]
    environment:
      <<: *muzero-env
      MUZERO_GRPC_PORT: "50053"
      MUZERO_METRICS_PORT: "9103"
      MUZERO_OUT: /data/out
    volumes:
      - evaluation:/data/out
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "muzero", "health", "--address", "127.0.0.1:50053"]
    depends_on:
      learner:
        condition: service_healthy

  reanalyze:
    <<: *muzero
    command: ["reanalyze"]
    environment:
      <<: *muzero-env
      MUZERO_GRPC_PORT: "50055"
      MUZERO_METRICS_PORT: "9105"
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "muzero", "health", "--address", "127.0.0.1:50055"]
    depends_on:
      replay:
        condition: service_healthy
      learner:
        condition: service_healthy
    deploy: {}  # Swarm: runs on any node

  # stateless: `--scale actor=N` (or MUZERO_ACTORS) adds replicas, each with its own network
  # namespace, so the fixed ports never clash; Prometheus finds every replica through DNS
  actor:
    <<: *muzero
    command: ["actor"]
    environment:
      <<: *muzero-env
      MUZERO_GRPC_PORT: "50054"
      MUZERO_METRICS_PORT: "9104"
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "muzero", "health", "--address", "127.0.0.1:50054"]
    depends_on:
      replay:
        condition: service_healthy
      learner:
        condition: service_healthy
    deploy:
      replicas: ${MUZERO_ACTORS:-2}
      # Swarm: the service name resolves to every task (not one virtual IP), for Prometheus
      endpoint_mode: dnsrr

  prometheus:
    image: ${PROMETHEUS_IMAGE:-prom/prometheus:v2.53.3}
    command:
      - --config.file=/etc/prometheus/prometheus.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=${PROMETHEUS_RETENTION:-30d}
    configs:
      - source: prometheus-config
        target: /etc/prometheus/prometheus.yml
      - source: prometheus-alerts
        target: /etc/prometheus/alerts.yml
    volumes:
      - prometheus-data:/prometheus
    ports:
      - "${MUZERO_PUBLISH_ADDRESS:-127.0.0.1}:${PROMETHEUS_PORT:-9090}:9090"
    healthcheck:
      test: ["CMD", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1:9090/-/ready"]
      interval: 10s
      timeout: 5s
      retries: 6
    restart: unless-stopped
    deploy: *stateful-deploy

  grafana:
    image: ${GRAFANA_IMAGE:-grafana/grafana:11.3.0}
    # first-start.sh: no default password. GRAFANA_ADMIN_PASSWORD when given, else one generated
    # when Grafana first creates its database, printed to this log; then the image's /run.sh
    entrypoint: ["sh", "/etc/grafana/first-start.sh"]
    command: ["/run.sh"]
    environment:
      GF_SECURITY_ADMIN_USER: ${GRAFANA_ADMIN_USER:-admin}
      GF_SECURITY_ADMIN_PASSWORD: ${GRAFANA_ADMIN_PASSWORD:-}
      GF_USERS_ALLOW_SIGN_UP: "false"
      # anyone who reaches the port (127.0.0.1 unless MUZERO_PUBLISH_ADDRESS) sees the dashboard
      # and can change nothing
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
      GF_ANALYTICS_REPORTING_ENABLED: "false"
      GF_DASHBOARDS_DEFAULT_HOME_DASHBOARD_PATH: /etc/grafana/dashboards/muzero.json
    configs:
      - source: grafana-first-start
        target: /etc/grafana/first-start.sh
      - source: grafana-datasource
        target: /etc/grafana/provisioning/datasources/prometheus.yml
      - source: grafana-dashboard-provider
        target: /etc/grafana/provisioning/dashboards/muzero.yml
      - source: grafana-dashboard
        target: /etc/grafana/dashboards/muzero.json
    volumes:
      - grafana-data:/var/lib/grafana
    ports:
      - "${MUZERO_PUBLISH_ADDRESS:-127.0.0.1}:${GRAFANA_PORT:-3000}:3000"
    healthcheck:
      test: ["CMD", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1:3000/api/health"]
      interval: 10s
      timeout: 5s
      retries: 6
    depends_on:
      prometheus:
        condition: service_healthy
    restart: unless-stopped
    deploy: *stateful-deploy

volumes:
  redis-data:
  checkpoints:
  evaluation:
  prometheus-data:
  grafana-data:

configs:
  prometheus-config:
    file: ./deploy/prometheus/prometheus.yml
  prometheus-alerts:
    file: ./deploy/prometheus/alerts.yml
  grafana-first-start:
    file: ./deploy/grafana/first-start.sh
  grafana-datasource:
    file: ./deploy/grafana/provisioning/datasources/prometheus.yml
  grafana-dashboard-provider:
    file: ./deploy/grafana/provisioning/dashboards/muzero.yml
  grafana-dashboard:
    file: ./deploy/grafana/dashboards/muzero.json
