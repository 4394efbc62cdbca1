#!/bin/sh
# Entrypoint of compose.yaml's services (mounted read-only, not in the image): waits
# until every service name of the project resolves on the compose network (podman's
# aardvark-dns or Docker's embedded DNS; addresses are the network's own, assigned at
# start), writes this container's Cyclone config with the one generator
# (cefc-dds-config: NetworkInterface = its own address, multicast off, the services'
# addresses as unicast peers, CEFC_DDS_ARGS appended, e.g. --keystore /etc/cefc/keys
# --enclave robot_1), then execs PROGRAM ARGS... --dds-config /tmp/dds.xml.
#   compose-start.sh SELF PROGRAM ARGS...    env: CEFC_SERVICES, CEFC_DOMAIN, CEFC_DDS_ARGS
# Exit 3 when a name does not resolve within 60 s (nothing else is contacted).
set -eu
self=$1
shift
peers="" me=""
for s in $CEFC_SERVICES; do
  n=0
  while :; do
    a=$(getent ahostsv4 "$s" | awk 'NR == 1 {print $1}')
    [ -z "$a" ] || break
    n=$((n + 1))
    [ "$n" -lt 600 ] || { echo "compose-start.sh: service $s does not resolve" >&2; exit 3; }
    sleep 0.1
  done
  peers="$peers --peer $a"
  [ "$s" != "$self" ] || me=$a
done
[ -n "$me" ] || { echo "compose-start.sh: $self is not in CEFC_SERVICES" >&2; exit 3; }
# shellcheck disable=SC2086  # peers and CEFC_DDS_ARGS are word lists
cefc-dds-config --domain "$CEFC_DOMAIN" --participants 1 --interface "$me" $peers \
  ${CEFC_DDS_ARGS:-} --output /tmp/dds.xml
exec "$@" --dds-config /tmp/dds.xml
