# deploy/ansible/inventory.example.yml: the hosts of one experiment (copy and edit).
#   ansible-playbook -i inventory.yml provision.yml        # once per host set / package
#   ansible-playbook -i inventory.yml run-experiment.yml   # one run, results on the operator
# Groups: cefc_plant (exactly one host) and cefc_robots (each with cefc_robots: its
# robot ids; every robot 1..n of the scenario on exactly one host). A host may be in both.
# cefc_address: the address the host's DDS traffic uses (its Cyclone config is pinned to
# it; every host's is a unicast peer of every other).
all:
  vars:
    ansible_user: root
    cefc_deb: /path/to/cefc_0.2.0_amd64.deb      # on the operator (issue 17: make package)
    cefc_scenario: "{{ playbook_dir }}/../../scenarios/paper.yaml"
    cefc_domain: 42
    cefc_mode: realtime                          # realtime | lockstep
    cefc_keystore: ""                            # a `cefc keys` keystore on the operator, or "" (no DDS Security)
    cefc_results: "{{ playbook_dir }}/results"   # on the operator: run-experiment.yml's output
    cefc_figures: true                           # false: cefc collect --no-figures (no python3-matplotlib on the operator)
  children:
    cefc_plant:
      hosts:
        pc0: {ansible_host: 192.168.10.10, cefc_address: 192.168.10.10}
    cefc_robots:
      hosts:
        pc1: {ansible_host: 192.168.10.11, cefc_address: 192.168.10.11, cefc_robots: [1]}
        pc2: {ansible_host: 192.168.10.12, cefc_address: 192.168.10.12, cefc_robots: [2]}
