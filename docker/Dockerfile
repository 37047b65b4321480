# syntax=docker/dockerfile:1
# Mimic server image: multi-stage build, non-root runtime, health check.
# Build from the repository root:  docker build -f docker/Dockerfile -t mimic .
# (Needs a Docker engine; none was available where this was written, so the
#  image itself is unbuilt. docker/check-runtime.sh checks the runtime stage
#  without one — see docker/README.md.)

# --- build stage -------------------------------------------------------------
# The cache mounts need BuildKit (the default builder since Docker 23); they
# keep the crate registry and the target directory between builds, so an edit
# rebuilds only the crates it touches.
FROM rust:1-slim-bookworm AS build
WORKDIR /src
COPY . .
RUN --mount=type=cache,target=/usr/local/cargo/registry \
    --mount=type=cache,target=/src/target \
    cargo build --release --locked -p mimic --bin mimic \
 && strip target/release/mimic \
 && cp target/release/mimic /usr/local/bin/mimic

# --- runtime stage -----------------------------------------------------------
FROM debian:bookworm-slim
RUN groupadd --system --gid 10001 mimic \
 && useradd --system --uid 10001 --gid mimic --home-dir /data --shell /usr/sbin/nologin mimic \
 && mkdir -p /data && chown mimic:mimic /data
COPY --from=build /usr/local/bin/mimic /usr/local/bin/mimic
USER mimic:mimic
ENV MIMIC_ADDR=0.0.0.0:8080 \
    MIMIC_DATA=/data \
    RUST_LOG=info
VOLUME ["/data"]
EXPOSE 8080
# bash's /dev/tcp keeps the image free of curl/wget.
HEALTHCHECK --interval=15s --timeout=3s --start-period=10s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && grep -q '\"ok\"' <&3"]
# SIGTERM triggers the server's graceful shutdown (rooms closed with 1001).
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/mimic"]
CMD ["serve"]
