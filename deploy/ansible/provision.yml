# deploy/ansible/provision.yml: makes each host of the inventory (inventory.example.yml)
# ready to run its part of an experiment:
#   - installs the cefc Debian package from the operator's file {{ cefc_deb }} (apt
#     resolves its Depends from the host's archive; Ansible's apt module needs
#     python3-apt on the host, else it installs it from the archive first; with
#     cefc_root set, unpacked under it instead: group_vars/all.yml; the paths below are
#     then under cefc_root);
#   - /etc/cefc/scenario.yaml (the operator's {{ cefc_scenario }});
#   - the host's Cyclone config(s), made on the host by the package's cefc-dds-config:
#     pinned to cefc_address, every host as a unicast peer, multicast off; with a
#     keystore one config per process (/etc/cefc/dds-<enclave>.xml, its enclave), else
#     one (/etc/cefc/dds.xml);
#   - with {{ cefc_keystore }}: only the host's own enclaves (plant, robot_<i>) copied to
#     /etc/cefc/keys/enclaves/, mode 0700 (never the keystore's private/);
#   - the environment files of the systemd units (/etc/cefc/plant.env, agent-<i>.env)
#     with the right robot ids; the units are enabled (not started) where systemd runs.
# Idempotent. Checks first: one plant host, every robot on one host.
- name: checks on the inventory
  hosts: localhost
  gather_facts: false
  tasks:
    - name: one plant host
      ansible.builtin.assert:
        that: groups['cefc_plant'] | length == 1
        fail_msg: "group cefc_plant has {{ groups['cefc_plant'] | length }} hosts (exactly one runs the plant)"
    - name: no robot on two hosts
      vars:
        ids: "{{ groups['cefc_robots'] | map('extract', hostvars, 'cefc_robots') | flatten }}"
      ansible.builtin.assert:
        that: ids | length == ids | unique | length
        fail_msg: "robots {{ ids }}: a robot is on two hosts"

- name: provision the cefc hosts
  hosts: cefc_plant:cefc_robots
  gather_facts: true
  vars:
    robots: "{{ cefc_robots | default([]) }}"
    enclaves: "{{ (['plant'] if inventory_hostname in groups['cefc_plant'] else []) + (robots | map('regex_replace', '^', 'robot_') | list) }}"
    peers: "{{ (groups['cefc_plant'] + groups['cefc_robots']) | unique | map('extract', hostvars, 'cefc_address') | list }}"
    busiest: "{{ (groups['cefc_plant'] + groups['cefc_robots']) | unique | map('extract', hostvars) | map(attribute='cefc_robots', default=[]) | map('length') | max + 1 }}"
  tasks:
    - name: "{{ cefc_etc }} and {{ cefc_state }}"
      ansible.builtin.file: {path: "{{ item }}", state: directory, mode: "0755"}
      loop: ["{{ cefc_etc }}", "{{ cefc_state }}"]
    - name: the package file on the host
      ansible.builtin.copy: {src: "{{ cefc_deb }}", dest: "{{ cefc_state }}/cefc.deb", mode: "0644"}
    - name: the package (apt)
      when: cefc_prefix | length == 0
      ansible.builtin.apt: {deb: "{{ cefc_state }}/cefc.deb"}
    - name: the package (unpacked under cefc_root)
      when: cefc_prefix | length > 0
      ansible.builtin.command: {argv: [dpkg-deb, -x, "{{ cefc_state }}/cefc.deb", "{{ cefc_prefix }}"]}
      changed_when: true
    - name: the scenario
      ansible.builtin.copy: {src: "{{ cefc_scenario }}", dest: "{{ cefc_etc }}/scenario.yaml", mode: "0644"}
    - name: the enclaves of this host's processes only
      when: (cefc_keystore | default('')) | length > 0
      ansible.builtin.copy:
        src: "{{ cefc_keystore }}/enclaves/{{ item }}/"
        dest: "{{ cefc_etc }}/keys/enclaves/{{ item }}/"
        mode: "0600"
        directory_mode: "0700"
      loop: "{{ enclaves }}"
    - name: the Cyclone config of each process (DDS Security) or of the host
      ansible.builtin.command:
        argv: "{{ [cefc_bin ~ 'cefc-dds-config', '--domain', cefc_domain | string, '--participants', (busiest | int + 1) | string,
                   '--interface', cefc_address] + (peers | map('regex_replace', '^(.*)$', '--peer=\\1') | list)
                  + (['--keystore', cefc_etc ~ '/keys', '--enclave', item, '--output', cefc_etc ~ '/dds-' ~ item ~ '.xml']
                     if (cefc_keystore | default('')) | length > 0 else ['--output', cefc_etc ~ '/dds.xml']) }}"
      loop: "{{ enclaves if (cefc_keystore | default('')) | length > 0 else ['host'] }}"
      changed_when: true
    - name: plant.env
      when: inventory_hostname in groups['cefc_plant']
      ansible.builtin.copy:
        dest: "{{ cefc_etc }}/plant.env"
        mode: "0644"
        content: |
          SCENARIO={{ cefc_etc }}/scenario.yaml
          DOMAIN={{ cefc_domain }}
          DDS_CONFIG={{ cefc_etc }}/{{ 'dds-plant.xml' if (cefc_keystore | default('')) | length > 0 else 'dds.xml' }}
          OUT={{ cefc_state }}/plant
          MODE={{ cefc_mode }}
          ROBOTS=all
          EXTRA_ARGS={{ cefc_sets | default([]) | map('regex_replace', '^', '--set ') | join(' ') }}
    - name: agent-<i>.env
      ansible.builtin.copy:
        dest: "{{ cefc_etc }}/agent-{{ item }}.env"
        mode: "0644"
        content: |
          SCENARIO={{ cefc_etc }}/scenario.yaml
          DOMAIN={{ cefc_domain }}
          DDS_CONFIG={{ cefc_etc }}/{{ ('dds-robot_' ~ item ~ '.xml') if (cefc_keystore | default('')) | length > 0 else 'dds.xml' }}
          OUT={{ cefc_state }}/agent-{{ item }}
          MODE={{ cefc_mode }}
          EXTRA_ARGS={{ cefc_sets | default([]) | map('regex_replace', '^', '--set ') | join(' ') }}
      loop: "{{ robots }}"
    - name: the units enabled (systemd hosts)
      when: cefc_systemd | bool
      ansible.builtin.systemd:
        name: "{{ item }}"
        enabled: true
        daemon_reload: true
      loop: "{{ (['cefc-plant.service'] if inventory_hostname in groups['cefc_plant'] else [])
                + (robots | map('regex_replace', '^(.*)$', 'cefc-agent@\\1.service') | list) }}"
