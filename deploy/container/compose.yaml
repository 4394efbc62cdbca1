# Plant + 3 agents on a user-defined bridge network, lockstep, one Cyclone config per
# container (mounted read-only). Make the configs first, then start:
#   deploy/container/make-configs.sh            # writes deploy/container/dds/*.xml
#   docker compose -f deploy/container/compose.yaml up --abort-on-container-exit
#   results: deploy/container/results/{plant,agent1,agent2,agent3}/
# Each container pins Cyclone to its fixed address on cefc-net, multicast off, every
# container in Peers (DESIGN.md "Network safety"). The scenario must have 3 followers
# (robots: 4 entries), e.g. scenarios/chain3.yaml made by make-configs.sh.
name: cefc

x-agent: &agent
  image: cefc:latest
  build: {context: ../.., dockerfile: deploy/container/Dockerfile}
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
              "--dds-config", "/etc/cefc/dds/plant.xml", "--start-timeout-ms", "60000"]
    networks: {cefc-net: {ipv4_address: 172.28.0.10}}
  agent1:
    <<: *agent
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "1",
              "--out", "/var/lib/cefc/results/agent1", "--mode", "lockstep",
              "--domain", "42", "--dds-config", "/etc/cefc/dds/agent1.xml"]
    networks: {cefc-net: {ipv4_address: 172.28.0.11}}
  agent2:
    <<: *agent
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "2",
              "--out", "/var/lib/cefc/results/agent2", "--mode", "lockstep",
              "--domain", "42", "--dds-config", "/etc/cefc/dds/agent2.xml"]
    networks: {cefc-net: {ipv4_address: 172.28.0.12}}
  agent3:
    <<: *agent
    command: ["--scenario", "/etc/cefc/scenario.yaml", "--id", "3",
              "--out", "/var/lib/cefc/results/agent3", "--mode", "lockstep",
              "--domain", "42", "--dds-config", "/etc/cefc/dds/agent3.xml"]
    networks: {cefc-net: {ipv4_address: 172.28.0.13}}

networks:
  cefc-net:
    driver: bridge
    internal: true   # DDS traffic stays between the containers
    ipam:
      config: [{subnet: 172.28.0.0/24}]
