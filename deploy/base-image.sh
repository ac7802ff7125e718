#!/bin/sh
# Builds a Debian bookworm base image with python3 from Debian's packages, for hosts that reach no image registry:
#     deploy/base-image.sh [IMAGE] [ENGINE]      (default localhost/selfnav-base:bookworm, podman)
# debootstrap --variant=minbase into build/base-rootfs (root needed), then the folder imported as an image.
# Does nothing when IMAGE exists already (remove it to rebuild: `podman rmi IMAGE`).
set -eu
IMAGE=${1:-localhost/selfnav-base:bookworm}
ENGINE=${2:-podman}
MIRROR=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
ROOTFS=build/base-rootfs
if "$ENGINE" image exists "$IMAGE" 2>/dev/null || "$ENGINE" image inspect "$IMAGE" >/dev/null 2>&1; then
    echo "base image $IMAGE exists"; exit 0
fi
command -v debootstrap >/dev/null || { echo "base-image.sh: debootstrap is not installed (apt-get install debootstrap)" >&2; exit 2; }
[ "$(id -u)" = 0 ] || { echo "base-image.sh: debootstrap needs root" >&2; exit 2; }
rm -rf "$ROOTFS"
mkdir -p build
debootstrap --variant=minbase --include=python3,python3-venv,ca-certificates bookworm "$ROOTFS" "$MIRROR"
rm -rf "$ROOTFS"/var/cache/apt/archives/*.deb "$ROOTFS"/var/lib/apt/lists/*
tar -C "$ROOTFS" -c . | "$ENGINE" import --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change 'CMD ["/bin/sh"]' - "$IMAGE"
rm -rf "$ROOTFS"
echo "base image $IMAGE built"
