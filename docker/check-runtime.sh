#!/usr/bin/env bash
# Checks the Dockerfile's runtime stage without a Docker engine: builds a
# Debian bookworm minbase root with debootstrap, repeats the stage's user and
# volume commands in it, starts the release binary as the unprivileged user
# and runs the image's HEALTHCHECK command, then stops it with SIGTERM.
# Needs root, debootstrap and network access to a Debian mirror.
# Usage: docker/check-runtime.sh [ROOTFS_DIR]   (default /tmp/mimic-rootfs)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=${1:-/tmp/mimic-rootfs}
PORT=${PORT:-8180}
[ -x "$ROOT/bin/bash" ] || debootstrap --variant=minbase bookworm "$ROOT" http://deb.debian.org/debian
cargo build --release -p mimic --bin mimic
install -m 0755 target/release/mimic "$ROOT/usr/local/bin/mimic"
chroot "$ROOT" /bin/bash -c 'getent group mimic >/dev/null || groupadd --system --gid 10001 mimic;
  id mimic >/dev/null 2>&1 || useradd --system --uid 10001 --gid mimic --home-dir /data --shell /usr/sbin/nologin mimic;
  mkdir -p /data && chown mimic:mimic /data'
mountpoint -q "$ROOT/proc" || mount -t proc proc "$ROOT/proc"
trap 'umount "$ROOT/proc" 2>/dev/null || true' EXIT
chroot "$ROOT" /usr/bin/env -i PATH=/usr/local/bin:/usr/bin:/bin MIMIC_ADDR=127.0.0.1:$PORT \
  MIMIC_DATA=/data RUST_LOG=info setpriv --reuid=mimic --regid=mimic --init-groups \
  /usr/local/bin/mimic serve &
PID=$!
for _ in $(seq 50); do
  chroot "$ROOT" bash -c "exec 3<>/dev/tcp/127.0.0.1/$PORT" 2>/dev/null && break
  sleep 0.2
done
# The HEALTHCHECK command of docker/Dockerfile, with the port.
chroot "$ROOT" setpriv --reuid=mimic --regid=mimic --init-groups bash -c \
  "exec 3<>/dev/tcp/127.0.0.1/$PORT && printf 'GET /healthz HTTP/1.0\r\n\r\n' >&3 && grep -q '\"ok\"' <&3"
echo "health check passed; server runs as $(ps -o user= -p "$(pgrep -f "mimic serve" -n)")"
kill -TERM "$PID"
wait "$PID"
echo "stopped by SIGTERM with status $?"
