# Plant + 3 agents on a user-defined internal bridge network, lockstep, one Cyclone
# config per container (mounted read-only). With podman (this is what
# tests/deploy/container_compose_test.sh runs; run from deploy/container/):
#   ./build-image.sh                          # the image, localhost/cefc:latest (cached)
#   ./make-configs.sh [CEFC_DDS_CONFIG]       # dds/*.xml, scenario.yaml, results/
#   podman-compose --podman-args "--runtime runc --cgroup-manager cgroupfs" \
#     --podman-run-args "--ulimit nofile=1024:1024 --ulimit nproc=1024:1024" up
#   podman-compose down                       # removes containers, pod and network
#   results: results/{plant,agent1,agent2,agent3}/robot_<i>.csv
# (the --podman-args/--podman-run-args are this machine's: runc, cgroupfs, explicit
# limits; elsewhere plain `podman-compose up` or `docker compose up`.) `up` returns when
# all four have exited: the agents stop at the plant's stop tick.
# Secure (DDS Security, keystore from `cefc keys`; each container mounts only its
# enclave, read-only):
#   ./make-configs.sh CEFC_DDS_CONFIG . KEYSTORE_DIR   # + keys/enclaves/<name>/, configs with <Security>
#   podman-compose ... -f compose.yaml -f compose.secure.yaml up
# Each container pins Cyclone to its fixed address on cefc-net, multicast off, every
# container in Peers (deploy/README.md "Network safety"); `internal: true`: no route out.
# The scenario must have 3 followers (robots: 4 entries), e.g. make-configs.sh's.
name: cefc

x-agent: &agent
  image: localhost/cefc:latest
  restart: "no"
  stop_signal: SIGTERM
  stop_grace_period: 5s
  volumes:
    - ./dds:/etc/cefc/dds:ro
    - ./scenario.yaml:/etc/cefc/scenario.yaml:ro
    - ./results:/var/lib/cefc/results

services:
  plant:
    <<: *agent
    entrypoint: ["/usr/local/bin/cefc-plant"]
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--out", "/var/lib/cefc/results/plant",
              "--robots", "all", "--mode", "lockstep", "--domain", "42",
              "--dds-config", "/etc/cefc/dds/plant.xml", "--start-timeout-ms", "60000",
              "--ready-dir", "/var/lib/cefc/results/ready"]
    networks: {cefc-net: {ipv4_address: 172.28.0.10}}
  agent1:
    <<: *agent
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "1",
              "--out", "/var/lib/cefc/results/agent1", "--mode", "lockstep",
              "--domain", "42", "--dds-config", "/etc/cefc/dds/agent1.xml",
              "--ready-dir", "/var/lib/cefc/results/ready"]
    networks: {cefc-net: {ipv4_address: 172.28.0.11}}
  agent2:
    <<: *agent
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "2",
              "--out", "/var/lib/cefc/results/agent2", "--mode", "lockstep",
              "--domain", "42", "--dds-config", "/etc/cefc/dds/agent2.xml",
              "--ready-dir", "/var/lib/cefc/results/ready"]
    networks: {cefc-net: {ipv4_address: 172.28.0.12}}
  agent3:
    <<: *agent
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "3",
              "--out", "/var/lib/cefc/results/agent3", "--mode", "lockstep",
              "--domain", "42", "--dds-config", "/etc/cefc/dds/agent3.xml",
              "--ready-dir", "/var/lib/cefc/results/ready"]
    networks: {cefc-net: {ipv4_address: 172.28.0.13}}

networks:
  cefc-net:
    driver: bridge
    internal: true   # DDS traffic stays between the containers
    ipam:
      config: [{subnet: 172.28.0.0/24}]
