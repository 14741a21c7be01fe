# Added to docker-compose.yml where no registry can be reached (after `muzero images`):
#   eval "$(muzero images --print-env)"
#   docker compose -f docker-compose.yml -f deploy/compose.offline.yml up -d --scale actor=8
# Grafana has no offline image, so it starts only when asked for (`--profile grafana`, once a
# grafana/grafana image is on the machine); Prometheus's own page shows every series meanwhile.
services:
  grafana:
    profiles: [grafana]
