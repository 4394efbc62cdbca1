# Override for compose.yaml: each service mounts its own enclave of the keystore
# read-only at the path its config names (make-configs.sh with a KEYSTORE_DIR writes
# configs with <Security> pointing at /etc/cefc/keys/enclaves/<name>/ and copies the
# enclaves to keys/, owned by the image's user, uid 990).
#   podman-compose ... -f compose.yaml -f compose.secure.yaml up
services:
  plant:
    volumes: ["./keys/enclaves/plant:/etc/cefc/keys/enclaves/plant:ro"]
  agent1:
    volumes: ["./keys/enclaves/robot_1:/etc/cefc/keys/enclaves/robot_1:ro"]
  agent2:
    volumes: ["./keys/enclaves/robot_2:/etc/cefc/keys/enclaves/robot_2:ro"]
  agent3:
    volumes: ["./keys/enclaves/robot_3:/etc/cefc/keys/enclaves/robot_3:ro"]
