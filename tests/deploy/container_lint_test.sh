#!/usr/bin/env bash
# deploy/container, checked statically (the container_* tests run it with podman):
# compose.yaml is valid YAML with plant + 3 agents on one internal network, each started
# through compose-start.sh with its own service name and every service in
# CEFC_SERVICES; compose-start.sh's generator call, run here with the host's
# cefc-dds-config on four made-up addresses, gives a config pinned to the container's
# address, multicast off, the four as peers; compose.secure.yaml mounts each service's
# own enclave read-only; the Dockerfile is Debian 12 (its base ARG defaults to
# debian:12-slim), apt only, installs the cefc package (no compiler), entrypoint cefc-agent.
#   container_lint_test.sh CEFC_DDS_CONFIG_BINARY
set -euo pipefail
here=$(cd "$(dirname "$0")/../../deploy/container" && pwd)
gen=$(realpath "$1")
/usr/bin/python3 -c 'import yaml' 2> /dev/null || { echo "SKIP: /usr/bin/python3 has no yaml (python3-yaml)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# compose-start.sh with getent and cefc-dds-config stubbed by the real generator.
mkdir -p "$tmp/bin"
cat > "$tmp/bin/getent" <<'SH'
#!/bin/sh
case $2 in plant) echo "10.1.2.10 STREAM $2";; agent1) echo "10.1.2.11 STREAM";; agent2) echo "10.1.2.12 STREAM";; agent3) echo "10.1.2.13 STREAM";; esac
SH
sed "s#--output /tmp/dds.xml#--output $tmp/dds.xml#; s#--dds-config /tmp/dds.xml#--dds-config $tmp/dds.xml#" \
  "$here/compose-start.sh" > "$tmp/start.sh"
ln -s "$gen" "$tmp/bin/cefc-dds-config"
chmod +x "$tmp/bin/getent"
PATH="$tmp/bin:$PATH" CEFC_SERVICES="plant agent1 agent2 agent3" CEFC_DOMAIN=42 \
  sh "$tmp/start.sh" agent2 /bin/echo > "$tmp/exec.out"
/usr/bin/python3 - "$here" "$tmp" <<'PY'
import re, sys, xml.etree.ElementTree as ET, yaml
here, tmp = sys.argv[1], sys.argv[2]
c = yaml.safe_load(open(f"{here}/compose.yaml"))
svc = c["services"]
assert sorted(svc) == ["agent1", "agent2", "agent3", "plant"], sorted(svc)
net = c["networks"]["cefc-net"]
assert net["driver"] == "bridge" and net.get("internal") is True, net
for name, s in svc.items():
    assert s["networks"] == ["cefc-net"], (name, s["networks"])
    ep = s["entrypoint"]
    assert ep[:3] == ["/bin/sh", "/etc/cefc/compose-start.sh", name], (name, ep)
    prog = "cefc-plant" if name == "plant" else "cefc-agent"
    assert ep[3] == f"/usr/bin/{prog}", (name, ep)
    assert s["environment"]["CEFC_SERVICES"].split() == ["plant", "agent1", "agent2", "agent3"]
    assert "--dds-config" not in s["command"], name   # compose-start.sh adds it
    assert "./compose-start.sh:/etc/cefc/compose-start.sh:ro" in s["volumes"], name
    if name.startswith("agent"):
        assert s["command"][s["command"].index("--id") + 1] == name[-1], name
sec = yaml.safe_load(open(f"{here}/compose.secure.yaml"))["services"]
for name, e in (("plant", "plant"), ("agent1", "robot_1"), ("agent2", "robot_2"), ("agent3", "robot_3")):
    assert sec[name]["volumes"] == [f"./keys/enclaves/{e}:/etc/cefc/keys/enclaves/{e}:ro"], name
    assert sec[name]["environment"]["CEFC_DDS_ARGS"] == f"--keystore /etc/cefc/keys --enclave {e}", name
assert open(f"{tmp}/exec.out").read().split() == ["--dds-config", f"{tmp}/dds.xml"]
ns = {"c": "https://cdds.io/config"}
x = ET.parse(f"{tmp}/dds.xml").getroot()
iface = x.find(".//c:NetworkInterface", ns).get("address")
mc = x.find(".//c:AllowMulticast", ns).text
peers = sorted(p.get("Address") for p in x.findall(".//c:Peer", ns))
assert iface == "10.1.2.12" and mc == "false" and x.find("c:Domain", ns).get("Id") == "42", (iface, mc)
assert peers == ["10.1.2.10", "10.1.2.11", "10.1.2.12", "10.1.2.13"], peers
d = open(f"{here}/Dockerfile").read()
args = dict(re.findall(r"^ARG\s+(\w+)=(\S+)", d, re.M))
froms = [args.get(f[2:-1], f) if f.startswith("${") else f
         for f in re.findall(r"^FROM\s+(\S+)", d, re.M)]
assert len(froms) == 1 and froms[0].startswith("debian:12"), froms
assert re.search(r'^ENTRYPOINT \["/usr/bin/cefc-agent"\]', d, re.M)
# From the package: apt installs it with its Depends; nothing is compiled in the image.
assert re.search(r"apt-get install .*/tmp/pkg/cefc_\*\.deb", d), "the image installs the cefc package"
assert "cmake" not in d and "build-essential" not in d
for bad in ("pip install", "curl ", "wget ", "add-apt-repository"):
    assert bad not in d, bad
print("OK: compose.yaml (4 services, internal cefc-net), compose-start.sh's config, "
      "compose.secure.yaml, Dockerfile checked")
PY
