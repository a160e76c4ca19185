# The rotorphase image: one static-enough binary on a slim Debian, run as a non-root user.
# Build from the repository root: docker build -f deploy/Dockerfile -t rotorphase .
FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src src
COPY migrations migrations
COPY cases cases
COPY api api
COPY benches benches
COPY examples examples
COPY tests tests
RUN cargo build --release --locked --bin rotorphase \
    && strip target/release/rotorphase

FROM debian:bookworm-slim
# the service's data live under /var/lib/rotorphase (the SQLite file, if used, and the solution
# cache); mount a volume there
RUN groupadd --system --gid 10001 rotorphase \
    && useradd --system --uid 10001 --gid rotorphase --home-dir /var/lib/rotorphase --create-home rotorphase
COPY --from=build /src/target/release/rotorphase /usr/local/bin/rotorphase
USER 10001:10001
WORKDIR /var/lib/rotorphase
ENV ROTORPHASE_LOG=info
EXPOSE 8080
ENTRYPOINT ["/usr/local/bin/rotorphase"]
CMD ["serve", "--addr", "0.0.0.0:8080", "--database", "sqlite:///var/lib/rotorphase/rotorphase.db", "--cache-dir", "/var/lib/rotorphase/cache"]
