# deploy/ansible/run-experiment.yml: one experiment on hosts made by provision.yml.
#   ansible-playbook -i inventory.yml run-experiment.yml [-e cefc_results=DIR]
# 1. start: the plant, then every agent of each host (systemd: `systemctl restart
#    cefc-plant`, `cefc-agent@<i>`; a host without systemd: the same command lines as
#    the units, in the background, pid in /var/lib/cefc/<name>.pid, exit code in
#    <name>.rc; paths under cefc_root when set: group_vars/all.yml);
# 2. readiness over DDS: `cefc wait-ready` on the plant's host (every agent announced);
# 3. the stop: waits until the plant has ended (its scenario's duration, lockstep: its
#    last step) and then the agents;
# 4. the records (each process's out/: robot_<i>.csv, agent_<i>.json, plant.json, and
#    its log) fetched to {{ cefc_results }}/hosts/<host>/ on the operator, then
#    `cefc collect` there (the standard results directory: summary.json, report.md,
#    figures) -- the same last step as deploy/hosts/launch.sh; cefc_collect: the
#    operator's cefc (default: cefc on PATH), cefc_figures: false for --no-figures (an
#    operator without python3-matplotlib). Fails when a process exited non-zero (a
#    systemd unit: its last run's Result and exit status).
# What the launcher does without provisioning (configs, copies, ssh starts, collect),
# this does on provisioned hosts: use launch.sh for one-off runs from a build, this for
# a fleet that keeps the package, configs and enclaves installed.
- name: start the plant
  hosts: cefc_plant
  gather_facts: true
  tasks:
    - name: the plant's records start empty
      ansible.builtin.file: {path: "{{ cefc_state }}/plant", state: absent}
    - name: cefc-plant (systemd)
      when: cefc_systemd | bool
      ansible.builtin.systemd: {name: cefc-plant.service, state: restarted}
    - name: cefc-plant (no systemd)
      when: not cefc_systemd | bool
      ansible.builtin.shell: |
        set -a; . {{ cefc_etc }}/plant.env; set +a
        mkdir -p "$OUT" && cd {{ cefc_state }} && rm -f plant.rc
        setsid sh -c '"$0" "$@"; echo $? > plant.rc' {{ cefc_bin }}cefc-plant --scenario "$SCENARIO" \
          --out "$OUT" --robots "$ROBOTS" --mode "$MODE" --domain "$DOMAIN" --dds-config "$DDS_CONFIG" $EXTRA_ARGS \
          < /dev/null > "$OUT/plant.log" 2>&1 &
        echo $! > plant.pid
      changed_when: true

- name: start the agents
  hosts: cefc_robots
  gather_facts: true
  tasks:
    - name: the agents' records start empty
      ansible.builtin.file: {path: "{{ cefc_state }}/agent-{{ item }}", state: absent}
      loop: "{{ cefc_robots }}"
    - name: cefc-agent@<i> (systemd)
      when: cefc_systemd | bool
      ansible.builtin.systemd: {name: "cefc-agent@{{ item }}.service", state: restarted}
      loop: "{{ cefc_robots }}"
    - name: cefc-agent <i> (no systemd)
      when: not cefc_systemd | bool
      ansible.builtin.shell: |
        set -a; . {{ cefc_etc }}/agent-{{ item }}.env; set +a
        mkdir -p "$OUT" && cd {{ cefc_state }} && rm -f agent-{{ item }}.rc
        setsid sh -c '"$0" "$@"; echo $? > agent-{{ item }}.rc' {{ cefc_bin }}cefc-agent --scenario "$SCENARIO" \
          --id {{ item }} --out "$OUT" --mode "$MODE" --domain "$DOMAIN" --dds-config "$DDS_CONFIG" $EXTRA_ARGS \
          < /dev/null > "$OUT/agent_{{ item }}.log" 2>&1 &
        echo $! > agent-{{ item }}.pid
      loop: "{{ cefc_robots }}"
      changed_when: true

- name: readiness and the stop
  hosts: cefc_plant
  gather_facts: false
  vars:
    n: "{{ groups['cefc_robots'] | map('extract', hostvars, 'cefc_robots') | flatten | length }}"
  tasks:
    - name: every agent announced (cefc wait-ready)
      ansible.builtin.shell: |
        set -a; . {{ cefc_etc }}/plant.env; set +a
        {{ cefc_bin }}cefc wait-ready --domain "$DOMAIN" --robots {{ n }} --dds-config "$DDS_CONFIG" --timeout 60
      changed_when: false
    - name: the plant has ended
      ansible.builtin.shell: |
        if [ -f {{ cefc_state }}/plant.pid ]; then ! kill -0 "$(cat {{ cefc_state }}/plant.pid)" 2> /dev/null
        else ! systemctl is-active --quiet cefc-plant.service; fi
      register: ended
      until: ended.rc == 0
      retries: 600
      delay: 1
      changed_when: false

- name: fetch the records
  hosts: cefc_plant:cefc_robots
  gather_facts: false
  tasks:
    - name: the agents have ended (at most 10 s after the plant)
      ansible.builtin.shell: |
        for i in {{ (cefc_robots | default([])) | join(' ') }}; do
          f={{ cefc_state }}/agent-$i.pid
          [ ! -f "$f" ] || ! kill -0 "$(cat "$f")" 2> /dev/null || exit 1
        done
      register: agents
      until: agents.rc == 0
      retries: 20
      delay: 0.5
      changed_when: false
    - name: the agents have ended (systemd)
      when: cefc_systemd | bool
      ansible.builtin.shell: |
        for i in {{ (cefc_robots | default([])) | join(' ') }}; do
          ! systemctl is-active --quiet cefc-agent@$i.service || exit 1
        done
      register: units
      until: units.rc == 0
      retries: 20
      delay: 0.5
      changed_when: false
    - name: the record files
      ansible.builtin.find:
        paths: "{{ ([cefc_state ~ '/plant'] if inventory_hostname in groups['cefc_plant'] else [])
                   + (cefc_robots | default([]) | map('string') | map('regex_replace', '^', cefc_state ~ '/agent-') | list) }}"
        patterns: "*.csv,*.json,*.log"
      register: records
    - name: to the operator
      ansible.builtin.fetch:
        src: "{{ item.path }}"
        dest: "{{ cefc_results }}/hosts/{{ inventory_hostname }}/"
        flat: true
      loop: "{{ records.files }}"
    - name: every process exited 0 (no systemd)
      ansible.builtin.shell: |
        cd {{ cefc_state }}
        for f in {{ (['plant.rc'] if inventory_hostname in groups['cefc_plant'] else [])
                    | union(cefc_robots | default([]) | map('string') | map('regex_replace', '^', 'agent-') | map('regex_replace', '$', '.rc') | list) | join(' ') }}; do
          [ "$(cat "$f" 2> /dev/null)" = 0 ] || { echo "${f%.rc} exited $(cat "$f" 2> /dev/null || echo '(no exit code)')"; exit 1; }
        done
      when: not cefc_systemd | default(false) | bool
      changed_when: false
    - name: every unit ended with exit 0 (systemd; a restarted agent counts by its last run)
      ansible.builtin.shell: |
        for u in {{ (['cefc-plant.service'] if inventory_hostname in groups['cefc_plant'] else [])
                    | union(cefc_robots | default([]) | map('string') | map('regex_replace', '^(.*)$', 'cefc-agent@\\1.service') | list) | join(' ') }}; do
          r=$(systemctl show -p Result --value "$u"); s=$(systemctl show -p ExecMainStatus --value "$u")
          [ "$r" = success ] && [ "$s" = 0 ] || { echo "$u: result $r, exit status $s (journalctl -u $u)"; exit 1; }
        done
      when: cefc_systemd | default(false) | bool
      changed_when: false

- name: the results directory
  hosts: localhost
  gather_facts: false
  tasks:
    - name: cefc collect
      ansible.builtin.command:
        argv: "{{ [cefc_collect | default('cefc'), 'collect', cefc_results, '--records', cefc_results ~ '/hosts',
                   '--scenario', cefc_scenario] + (cefc_sets | default([]) | map('regex_replace', '^', '--set=') | list)
                  + ([] if cefc_figures | default(true) | bool else ['--no-figures']) }}"
      changed_when: true
