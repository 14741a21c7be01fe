#!/bin/sh
# Grafana's entry point in docker-compose.yml: no default admin password anywhere.
# GRAFANA_ADMIN_PASSWORD (GF_SECURITY_ADMIN_PASSWORD) when given; otherwise, when Grafana is about
# to create its database (the first start on a new volume), a random one, printed to the log and
# kept in admin-password beside the database (mode 600). Grafana reads the variable only when it
# creates the database, so later starts change nothing. Then runs the image's own command.
set -eu
data="${GF_PATHS_DATA:-/var/lib/grafana}"
if [ -z "${GF_SECURITY_ADMIN_PASSWORD:-}" ]; then
  if [ ! -e "$data/grafana.db" ]; then
    password="$(head -c 18 /dev/urandom | base64 | tr -d '/+=\n')"
    mkdir -p "$data"
    (umask 077 && printf '%s\n' "$password" > "$data/admin-password")
    export GF_SECURITY_ADMIN_PASSWORD="$password"
    echo "first start: Grafana admin user '${GF_SECURITY_ADMIN_USER:-admin}', generated password: $password" \
         "(also in $data/admin-password; set GRAFANA_ADMIN_PASSWORD to choose one)"
  else
    echo "Grafana's database exists: the admin password is the one set at its first start" \
         "(generated ones are in $data/admin-password)"
    # an empty variable would not be ignored: let Grafana keep the database's password
    unset GF_SECURITY_ADMIN_PASSWORD
  fi
fi
exec "$@"
