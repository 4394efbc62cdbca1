#!/usr/bin/env bash
# deploy/container, checked statically (the container_* tests run them with podman):
# compose.yaml is valid YAML with plant + 3 agents on one user-defined network, each
# with a fixed address whose Cyclone config (made by make-configs.sh with
# cefc-dds-config) pins that address, multicast off, every service in Peers; the
# Dockerfile is Debian 12 (its base ARGs default to debian:12, debian:12-slim), apt
# only, CMake, entrypoint cefc-agent.
#   container_lint_test.sh CEFC_DDS_CONFIG_BINARY
set -euo pipefail
here=$(cd "$(dirname "$0")/../../deploy/container" && pwd)
gen=$1
/usr/bin/python3 -c 'import yaml' 2> /dev/null || { echo "SKIP: /usr/bin/python3 has no yaml (python3-yaml)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$here/make-configs.sh" "$gen" "$tmp" > /dev/null
/usr/bin/python3 - "$here" "$tmp" <<'PY'
import ipaddress, re, sys, xml.etree.ElementTree as ET, yaml
here, tmp = sys.argv[1], sys.argv[2]
c = yaml.safe_load(open(f"{here}/compose.yaml"))
svc = c["services"]
assert sorted(svc) == ["agent1", "agent2", "agent3", "plant"], sorted(svc)
net = c["networks"]["cefc-net"]
assert net["driver"] == "bridge" and net.get("internal") is True, net
subnet = ipaddress.ip_network(net["ipam"]["config"][0]["subnet"])
addrs = {}
for name, s in svc.items():
    a = ipaddress.ip_address(s["networks"]["cefc-net"]["ipv4_address"])
    assert a in subnet, (name, a)
    addrs[name] = str(a)
    cmd = s["command"]
    cfg = cmd[cmd.index("--dds-config") + 1]
    assert cfg == f"/etc/cefc/dds/{name}.xml", (name, cfg)
    assert any(v.startswith("./dds:/etc/cefc/dds") for v in s["volumes"]), name
    if name.startswith("agent"):
        assert cmd[cmd.index("--id") + 1] == name[-1], name
assert svc["plant"]["entrypoint"] == ["/usr/local/bin/cefc-plant"]
assert len(set(addrs.values())) == 4
ns = {"c": "https://cdds.io/config"}
for name, a in addrs.items():
    x = ET.parse(f"{tmp}/dds/{name}.xml").getroot()
    iface = x.find(".//c:NetworkInterface", ns).get("address")
    mc = x.find(".//c:AllowMulticast", ns).text
    peers = sorted(p.get("Address") for p in x.findall(".//c:Peer", ns))
    dom = x.find("c:Domain", ns).get("Id")
    assert iface == a and mc == "false" and peers == sorted(addrs.values()) and dom == "42", \
        (name, iface, mc, peers, dom)
d = open(f"{here}/Dockerfile").read()
args = dict(re.findall(r"^ARG\s+(\w+)=(\S+)", d, re.M))
froms = [args.get(f[2:-1], f) if f.startswith("${") else f
         for f in re.findall(r"^FROM\s+(\S+)", d, re.M)]
assert len(froms) == 2 and all(f.startswith("debian:12") for f in froms), froms
assert re.search(r'^ENTRYPOINT \["/usr/local/bin/cefc-agent"\]', d, re.M)
assert "cmake -S" in d and "cmake --build" in d
for bad in ("pip install", "curl ", "wget ", "add-apt-repository"):
    assert bad not in d, bad
print(f"OK: compose.yaml (4 services on {subnet}), 4 Cyclone configs, Dockerfile checked")
PY
