# Override for compose.yaml: DDS Security. Each service mounts only its own enclave,
# read-only (make-configs.sh OUT KEYSTORE_DIR copies them to keys/), and compose-start.sh
# adds `--keystore /etc/cefc/keys --enclave <name>` to its cefc-dds-config call.
#   podman-compose ... -f compose.yaml -f compose.secure.yaml up
services:
  plant:
    environment: {CEFC_DDS_ARGS: --keystore /etc/cefc/keys --enclave plant}
    volumes: ["./keys/enclaves/plant:/etc/cefc/keys/enclaves/plant:ro"]
  agent1:
    environment: {CEFC_DDS_ARGS: --keystore /etc/cefc/keys --enclave robot_1}
    volumes: ["./keys/enclaves/robot_1:/etc/cefc/keys/enclaves/robot_1:ro"]
  agent2:
    environment: {CEFC_DDS_ARGS: --keystore /etc/cefc/keys --enclave robot_2}
    volumes: ["./keys/enclaves/robot_2:/etc/cefc/keys/enclaves/robot_2:ro"]
  agent3:
    environment: {CEFC_DDS_ARGS: --keystore /etc/cefc/keys --enclave robot_3}
    volumes: ["./keys/enclaves/robot_3:/etc/cefc/keys/enclaves/robot_3:ro"]
