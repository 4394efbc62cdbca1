# Plant + 3 agents, one container each, on an internal network of the project, lockstep.
# With podman (what tests/deploy/container_compose_test.sh runs), from deploy/container/:
#   ./build-image.sh                         # the image, localhost/cefc:latest (cached)
#   ./make-configs.sh                        # scenario.yaml, results/
#   podman-compose --podman-args "--runtime runc --cgroup-manager cgroupfs" \
#     --podman-run-args "--ulimit nofile=1024:1024 --ulimit nproc=1024:1024" up
#   podman-compose down                      # removes the containers and the network
#   cefc collect results-dir --records results --scenario scenario.yaml
#                                            # the records -> results-dir/trajectory.csv,
#                                            # summary.json, report.md, figures/
#   records: results/{plant,agent1,agent2,agent3}/robot_<i>.csv, agent_<i>.json, plant.json
# (--podman-args/--podman-run-args are this machine's: runc, cgroupfs, explicit limits;
# elsewhere plain `podman-compose up` or `docker compose up`.) `up` returns when all
# four have exited: the agents stop at the plant's stop tick.
# Secure (DDS Security; each container mounts only its enclave, read-only):
#   ./make-configs.sh . KEYSTORE_DIR          # + keys/enclaves/<name>/
#   podman-compose ... -f compose.yaml -f compose.secure.yaml up
# Addresses: the network's own (podman-compose 1.0.3 ignores ipv4_address and ipam), so
# compose-start.sh resolves the four service names, and writes each container's Cyclone
# config with cefc-dds-config: its own address as NetworkInterface, multicast off, the
# four addresses as unicast peers. `internal: true`: no route out of the network.
# The scenario must have 3 followers (robots: 4 entries), e.g. make-configs.sh's.
name: cefc

x-agent: &agent
  image: localhost/cefc:latest
  restart: "no"
  stop_signal: SIGTERM
  stop_grace_period: 5s
  environment: &env
    CEFC_SERVICES: plant agent1 agent2 agent3
    CEFC_DOMAIN: "42"
  networks: [cefc-net]
  volumes:
    - ./compose-start.sh:/etc/cefc/compose-start.sh:ro
    - ./scenario.yaml:/etc/cefc/scenario.yaml:ro
    - ./results:/var/lib/cefc/results

services:
  plant:
    <<: *agent
    entrypoint: ["/bin/sh", "/etc/cefc/compose-start.sh", "plant", "/usr/bin/cefc-plant"]
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--out", "/var/lib/cefc/results/plant",
              "--robots", "all", "--mode", "lockstep", "--domain", "42",
              "--start-timeout-ms", "60000", "--ready-dir", "/var/lib/cefc/results/ready"]
  agent1:
    <<: *agent
    entrypoint: ["/bin/sh", "/etc/cefc/compose-start.sh", "agent1", "/usr/bin/cefc-agent"]
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "1",
              "--out", "/var/lib/cefc/results/agent1", "--mode", "lockstep",
              "--domain", "42", "--ready-dir", "/var/lib/cefc/results/ready"]
  agent2:
    <<: *agent
    entrypoint: ["/bin/sh", "/etc/cefc/compose-start.sh", "agent2", "/usr/bin/cefc-agent"]
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "2",
              "--out", "/var/lib/cefc/results/agent2", "--mode", "lockstep",
              "--domain", "42", "--ready-dir", "/var/lib/cefc/results/ready"]
  agent3:
    <<: *agent
    entrypoint: ["/bin/sh", "/etc/cefc/compose-start.sh", "agent3", "/usr/bin/cefc-agent"]
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "3",
              "--out", "/var/lib/cefc/results/agent3", "--mode", "lockstep",
              "--domain", "42", "--ready-dir", "/var/lib/cefc/results/ready"]

networks:
  cefc-net:
    driver: bridge
    internal: true   # DDS traffic stays between the containers
