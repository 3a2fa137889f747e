#!/usr/bin/env bash
# Installs the Debian 12 packages engram needs, only if some are missing, so
# that a second run costs a second. Run as root (or with sudo available).
set -euo pipefail

# Why each is here: docs/dependencies.md.
PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config clang-format
  clang libclang-rt-14-dev
  libpcl-dev libeigen3-dev
  libsqlite3-dev
  libpq-dev postgresql-15
  libcpp-httplib-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  zlib1g-dev
  nettle-dev curl wrk haproxy
  libembree-dev libtinyobjloader-dev
  libmujoco-dev
  python3 python3-pip python3-venv python3-numpy
  python3-yaml python3-jsonschema
  chromium
)
# The web console builds with node and npm (Debian 12's nodejs is 18); a
# node already on PATH (from NodeSource, nvm, ...) is used as it is.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "engram: installing ${#missing[@]} Debian packages: ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# postgresql-15 is installed for its binaries only: the tests start private
# servers of their own (tests/testing/postgres_cluster.h). Without this,
# Debian's package would create the system's "main" cluster and start it as
# a service.
if [[ " ${missing[*]} " == *" postgresql-15 "* ]]; then
  $SUDO mkdir -p /etc/postgresql-common/createcluster.d
  echo "create_main_cluster = off" |
    $SUDO tee /etc/postgresql-common/createcluster.d/engram.conf >/dev/null
fi
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
