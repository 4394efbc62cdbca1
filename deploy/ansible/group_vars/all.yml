# Paths the playbooks derive (playbook group_vars: set cefc_root in the inventory, not these).
# cefc_root "" (the default): the package installed by apt, /etc/cefc, /var/lib/cefc, the
# programs on PATH, systemd units where systemd runs. cefc_root DIR: the package unpacked
# under DIR (dpkg-deb -x; no apt, no systemd): for hosts without root or a test rig whose
# "hosts" share one filesystem (tests/deploy/ansible_test.sh).
cefc_prefix: "{{ cefc_root | default('') }}"
cefc_etc: "{{ cefc_prefix }}/etc/cefc"
cefc_state: "{{ cefc_prefix }}/var/lib/cefc"
cefc_bin: "{{ (cefc_prefix ~ '/usr/bin/') if cefc_prefix | length > 0 else '' }}"
cefc_systemd: "{{ cefc_prefix | length == 0 and ansible_service_mgr | default('') == 'systemd' }}"
