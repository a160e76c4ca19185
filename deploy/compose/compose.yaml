# One PostgreSQL, one API process and two workers, sharing a volume of solution files.
# From the repository root: ROTORPHASE_TOKEN=... docker compose -f deploy/compose/compose.yaml up
name: rotorphase

x-rotorphase: &rotorphase
  image: rotorphase:latest
  build:
    context: ../..
    dockerfile: deploy/Dockerfile
  environment:
    ROTORPHASE_TOKEN: ${ROTORPHASE_TOKEN:?set ROTORPHASE_TOKEN (at least 16 characters)}
    ROTORPHASE_LOG: info
  volumes:
    - solutions:/var/lib/rotorphase/cache
  depends_on:
    postgres:
      condition: service_healthy
  restart: unless-stopped
  # SIGTERM lets a worker finish its batch and release its job; give it the time
  stop_grace_period: 30s

services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_USER: rotorphase
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-rotorphase}
      POSTGRES_DB: rotorphase
    volumes:
      - database:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U rotorphase -d rotorphase"]
      interval: 2s
      timeout: 2s
      retries: 30

  api:
    <<: *rotorphase
    command:
      - serve
      - --role
      - api
      - --addr
      - 0.0.0.0:8080
      - --database
      - postgres://rotorphase:${POSTGRES_PASSWORD:-rotorphase}@postgres/rotorphase
      - --cache-dir
      - /var/lib/rotorphase/cache
    ports:
      - "127.0.0.1:8080:8080"

  worker:
    <<: *rotorphase
    command:
      - serve
      - --role
      - worker
      - --addr
      - 0.0.0.0:8080
      - --database
      - postgres://rotorphase:${POSTGRES_PASSWORD:-rotorphase}@postgres/rotorphase
      - --cache-dir
      - /var/lib/rotorphase/cache
    deploy:
      replicas: 2

volumes:
  database:
  solutions:
