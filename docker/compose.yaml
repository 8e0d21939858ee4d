# docker/compose.yaml: one strikelab lab server with its database on a named
# volume. From the repository root:
#   docker compose -f docker/compose.yaml build
#   docker compose -f docker/compose.yaml run --rm strikelab user add admin --role admin --db /data/strikelab.db
#   docker compose -f docker/compose.yaml up -d
# Put a TLS-terminating proxy in front before exposing it beyond the lab.
services:
  strikelab:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: strikelab:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - strikelab-data:/data
    stop_signal: SIGTERM
    stop_grace_period: 40s
    restart: unless-stopped
    read_only: true
    tmpfs:
      - /tmp
volumes:
  strikelab-data:
