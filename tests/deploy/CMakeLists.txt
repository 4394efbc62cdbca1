# Tests of deploy/: the multi-host launcher (dry run; a real run over network namespaces
# and over real ssh, root only), the systemd units (verified; booted with systemd as PID 1 in a container), the container files (statically, and run with podman)
# and the experiment script.
# Scripts exit 77 to skip (no root, no systemd-analyze, no python3-yaml, no podman).
set(_d ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME deploy_launch_dryrun COMMAND ${_d}/launch_dryrun_test.sh ${CMAKE_BINARY_DIR})
add_test(NAME deploy_launch_netns COMMAND ${_d}/launch_netns_test.sh ${CMAKE_BINARY_DIR})
add_test(NAME deploy_systemd_verify COMMAND ${_d}/systemd_verify_test.sh)
add_test(NAME deploy_container_lint
         COMMAND ${_d}/container_lint_test.sh $<TARGET_FILE:cefc-dds-config>)
set_tests_properties(deploy_launch_dryrun deploy_launch_netns deploy_systemd_verify
                     deploy_container_lint PROPERTIES
                     LABELS "integration;deploy" SKIP_RETURN_CODE 77 TIMEOUT 180)
# The namespaced run needs the processes and the reference simulator built; the dry run
# the local cefc (the scenario check) and cefc-dds-config.
set_tests_properties(deploy_launch_netns PROPERTIES
                     REQUIRED_FILES "$<TARGET_FILE:cefc-agent>;$<TARGET_FILE:cefc-plant>;$<TARGET_FILE:cefc>")
set_tests_properties(deploy_launch_dryrun PROPERTIES
                     REQUIRED_FILES "$<TARGET_FILE:cefc>;$<TARGET_FILE:cefc-dds-config>")
# The launcher over real ssh: three hosts of the ssh rig (tests/rig/ssh_rig.sh), the
# programs installed in one shared bin directory; realtime (converged), lockstep (==
# cefc sim) and lockstep with --keystore (each host only its enclave). Root only, else
# skipped. The realtime ones run alone (their timing is the test).
set(_bins "$<TARGET_FILE:cefc-agent>;$<TARGET_FILE:cefc-plant>;$<TARGET_FILE:cefc>;$<TARGET_FILE:cefc-dds-config>")
foreach(_m realtime lockstep secure)
  add_test(NAME deploy_launch_ssh_${_m} COMMAND ${_d}/launch_ssh_test.sh ${CMAKE_BINARY_DIR} ${_m})
endforeach()
# Hosts whose clocks differ (libfaketime: agent 1 +0.8 s, agent 2 -0.8 s, another
# monotonic epoch): converged, no fallback, the one-way latencies flagged.
add_test(NAME deploy_clocks_ssh COMMAND ${_d}/clocks_ssh_test.sh ${CMAKE_BINARY_DIR})
set(_ssh deploy_launch_ssh_realtime deploy_launch_ssh_lockstep deploy_launch_ssh_secure
         deploy_clocks_ssh)
set_tests_properties(${_ssh} PROPERTIES LABELS "integration;deploy" SKIP_RETURN_CODE 77
                     TIMEOUT 150 REQUIRED_FILES "${_bins}")
set_tests_properties(deploy_launch_ssh_realtime deploy_clocks_ssh PROPERTIES RUN_SERIAL ON)
# deploy/ansible against the ssh rig: provision.yml (the package from cpack, each host's
# config and env files) and run-experiment.yml (a realtime run, cefc collect on the
# operator): converged, the results directory. _secure: with cefc_keystore (cefc keys),
# each host only its own enclave and no other keystore file, a participant without a
# certificate sees nothing of the run (the plain one is its control). Root only, else
# skipped; needs every installed target (cpack), as `make test` builds them.
foreach(_m plain secure)
  set(_n deploy_ansible_ssh)
  if(_m STREQUAL "secure")
    set(_n deploy_ansible_ssh_secure)
  endif()
  add_test(NAME ${_n} COMMAND ${_d}/ansible_test.sh ${CMAKE_BINARY_DIR} ${_m})
  set_tests_properties(${_n} PROPERTIES LABELS "integration;deploy" SKIP_RETURN_CODE 77
                       TIMEOUT 300 RUN_SERIAL ON REQUIRED_FILES "${_bins};$<TARGET_FILE:cefc-netem>")
endforeach()
# deploy/slurm/ on a real single-node Slurm cluster (tests/rig/slurm_rig.sh: its own
# munged, slurmctld and slurmd, free ports, a temporary directory): a study as an array
# of 3 shards and a dependent merge equals the unsharded study row for row, and resumes;
# a distributed (lockstep) study too.
# Root and slurm-wlm/munge (deploy/install-deps.sh) only, else skipped.
add_test(NAME deploy_slurm_study COMMAND ${_d}/slurm_study_test.sh $<TARGET_FILE:cefc>)
set_tests_properties(deploy_slurm_study PROPERTIES LABELS "integration;deploy" SKIP_RETURN_CODE 77
                     TIMEOUT 300 REQUIRED_FILES "$<TARGET_FILE:cefc>;$<TARGET_FILE:cefc-agent>;$<TARGET_FILE:cefc-plant>")
add_test(NAME deploy_latency_loss_smoke
         COMMAND ${_d}/latency_loss_smoke_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_latency_loss_smoke PROPERTIES LABELS "integration;deploy"
                     SKIP_RETURN_CODE 77 TIMEOUT 180
                     REQUIRED_FILES "$<TARGET_FILE:cefc>;$<TARGET_FILE:cefc-agent>;$<TARGET_FILE:cefc-plant>;$<TARGET_FILE:cefc-netem>")
# Containers, for real (podman; skipped with 77 only where podman cannot run): one
# fixture builds the image (cached by a hash of the sources: minutes once, seconds
# after), then the lockstep runs in a pod, secure in a pod, on a per-container network
# and with podman-compose compare with the host's `cefc sim`. Serial: they share the
# image build and the 2 cores.
add_test(NAME deploy_container_image COMMAND ${_d}/container_image_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_container_image PROPERTIES FIXTURES_SETUP cefc_image TIMEOUT 1800)
# pod-secure: the pod run with DDS Security, a keystore from the host's `cefc keys`, each
# container its own enclave mounted read-only.
foreach(_m pod pod-secure net)
  add_test(NAME deploy_container_${_m}
           COMMAND ${_d}/container_run_test.sh ${CMAKE_BINARY_DIR} ${_m})
  set_tests_properties(deploy_container_${_m} PROPERTIES TIMEOUT 300)
endforeach()
add_test(NAME deploy_container_compose
         COMMAND ${_d}/container_compose_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_container_compose PROPERTIES TIMEOUT 300)
set(_ct deploy_container_pod deploy_container_pod-secure deploy_container_net
        deploy_container_compose)
# The host's cefc (the reference `cefc sim`, `cefc keys`) and cefc-dds-config (configs).
set_tests_properties(${_ct} PROPERTIES FIXTURES_REQUIRED cefc_image
                     REQUIRED_FILES "$<TARGET_FILE:cefc>;$<TARGET_FILE:cefc-dds-config>")
set_tests_properties(deploy_container_image ${_ct} PROPERTIES
                     LABELS "integration;deploy;container" SKIP_RETURN_CODE 77 RUN_SERIAL ON)
# Outside the build tree (cmake/install.cmake): `cmake --install` + examples/ built on
# their own against the prefix; the Debian packages installed by apt in a clean
# container (serial with the other container tests: the 2 cores, the base image).
add_test(NAME deploy_package_install COMMAND ${_d}/package_test.sh ${CMAKE_BINARY_DIR} install)
set_tests_properties(deploy_package_install PROPERTIES LABELS "integration;deploy" TIMEOUT 600
                     REQUIRED_FILES "$<TARGET_FILE:cefc>")
add_test(NAME deploy_package_container COMMAND ${_d}/package_test.sh ${CMAKE_BINARY_DIR} container)
set_tests_properties(deploy_package_container PROPERTIES LABELS "integration;deploy;container"
                     SKIP_RETURN_CODE 77 RUN_SERIAL ON TIMEOUT 900 REQUIRED_FILES "$<TARGET_FILE:cefc>")
# deploy/systemd booted, provisioned by deploy/ansible: a podman container with systemd
# as PID 1; provision.yml installs the package by apt and enables the plant and two
# agents; after a reboot they run, a SIGKILLed agent is restarted by systemd, every unit
# exits 0; then run-experiment.yml's systemd path runs a second experiment. Needs every
# installed target (cpack). Skips (77) only where podman cannot run a container.
add_test(NAME deploy_systemd_boot COMMAND ${_d}/systemd_boot_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_systemd_boot PROPERTIES LABELS "integration;deploy;container;systemd"
                     SKIP_RETURN_CODE 77 RUN_SERIAL ON TIMEOUT 420
                     REQUIRED_FILES "${_bins};$<TARGET_FILE:cefc-netem>")
