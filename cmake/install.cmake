# The installed layout of cefc (GNUInstallDirs), its CMake package and its Debian
# packages. Included by the top-level CMakeLists.txt after every folder is added, so
# this file is the one place that says what leaves the build tree:
#
#   bin/                      cefc, cefc-agent, cefc-plant, cefc-netem, cefc-dds-config
#   share/cefc/scripts/       the plotting scripts (tools/scripts.cpp looks there)
#   share/cefc/scenarios/     the scenarios;  share/cefc/studies/  the studies
#   share/cefc/systemd/env/   the units' environment examples
#   share/cefc/slurm/         deploy/slurm/: a study as a Slurm array job and its merge job
#   lib/systemd/system/       the units, with ExecStart= naming this prefix's bin/
#   share/doc/cefc/           README.md, docs/, deploy/README.md, netem/README.md
#   include/cefc/<lib>/       the headers, included as "cefc/<lib>/x.hpp" (their own include
#                             lines are spelled so at install time), so a fleet's own
#                             core/ or agent/ headers cannot clash with them
#   <libdir>/                 the static libraries
#   <libdir>/cmake/cefc/      cefcConfig.cmake, its version file and the exported targets
#
# Components: `runtime` (the Debian package cefc) and `dev` (libcefc-dev).
# Exported targets (namespace cefc::): the DDS-free side in cefcTargets.cmake (core,
# netem, runtime_stats, runtime, samples: the message set, agent: the follower library), the DDS side in cefcDdsTargets.cmake
# (dds, daemon, idl, io, agent_dds), loaded when Cyclone DDS is found or the component `dds` is
# asked for. In the build tree the same names exist as ALIAS targets, so examples/
# builds the same way in-tree and against an installed prefix.
# CMAKE_INSTALL_LIBDIR: the multiarch folder (the top-level CMakeLists.txt).
# Installing (cmake --install, cpack) never builds: `make build` comes first. Without
# this, cpack's preinstall step would build every target, the tests too.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The folders whose headers are installed (the exported libraries'). In the build tree
# build/include/cefc/<lib> links to the source folder, so code that spells the
# installed way (examples/) builds in-tree too.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include/cefc)
foreach(d ${CEFC_SOURCE_FOLDERS})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${d} ${PROJECT_BINARY_DIR}/include/cefc/${d} SYMBOLIC)
endforeach()
set(CEFC_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
set(_cefc_header_dirs core netem runtime agent agent_dds dds daemon idl io)

# target -> exported name, per export set.
set(_cefc_core_targets cefc_options:options cefc_core:core cefc_netem:netem
    cefc_runtime_stats:runtime_stats cefc_runtime:runtime cefc_samples:samples cefc_agent:agent)
set(_cefc_dds_targets cefc_dds:dds cefc_daemon:daemon cefc_idl_types:idl_types cefc_idl:idl cefc_io:io
    cefc_agent_dds:agent_dds)

function(_cefc_export set_name file_name)
  set(targets)
  foreach(pair ${ARGN})
    string(REPLACE ":" ";" pair "${pair}")
    list(GET pair 0 t)
    list(GET pair 1 name)
    set_target_properties(${t} PROPERTIES EXPORT_NAME ${name})
    get_target_property(type ${t} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      # The build tree's interface is the source root (headers as "<lib>/x.hpp");
      # the installed one is include/ (headers as "cefc/<lib>/x.hpp",
      # cmake/install_headers.cmake).
      get_target_property(dirs ${t} INTERFACE_INCLUDE_DIRECTORIES)
      list(TRANSFORM dirs REPLACE "^${PROJECT_SOURCE_DIR}$" "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
      set_property(TARGET ${t} PROPERTY INTERFACE_INCLUDE_DIRECTORIES
        ${dirs} $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    endif()
    add_library(cefc::${name} ALIAS ${t})
    list(APPEND targets ${t})
  endforeach()
  install(TARGETS ${targets} EXPORT ${set_name}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(EXPORT ${set_name} FILE ${file_name} NAMESPACE cefc::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cefc COMPONENT dev)
endfunction()
_cefc_export(cefcTargets cefcTargets.cmake ${_cefc_core_targets})
_cefc_export(cefcDdsTargets cefcDdsTargets.cmake ${_cefc_dds_targets})

string(REPLACE ";" "|" _cefc_folders_regex "${CEFC_SOURCE_FOLDERS}")
install(CODE "set(CEFC_HEADER_DIRS \"${_cefc_header_dirs}\")
set(CEFC_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
set(CEFC_INCLUDEDIR \"${CMAKE_INSTALL_INCLUDEDIR}\")
set(CEFC_FOLDERS_REGEX \"${_cefc_folders_regex}\")" COMPONENT dev)
install(SCRIPT cmake/install_headers.cmake COMPONENT dev)
# idl/wire.hpp includes the generated "cefc.h": it goes beside it (found by the
# quoted include's own-directory rule).
install(FILES ${PROJECT_BINARY_DIR}/idl/cefc.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cefc/idl
        COMPONENT dev)

configure_package_config_file(cmake/cefcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/cefcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cefc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/cefcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/cefcConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/cefcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cefc COMPONENT dev)

# The programs and what they read at run time.
install(TARGETS cefc cefc-agent cefc-plant cefc-netem cefc-dds-config
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(PROGRAMS tools/plot_run.py tools/plot_compare.py tools/plot_study.py tools/plot_stability.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cefc/scripts COMPONENT runtime)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cefc/scenarios COMPONENT runtime
        FILES_MATCHING PATTERN "*.yaml")
install(DIRECTORY studies/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cefc/studies COMPONENT runtime
        FILES_MATCHING PATTERN "*.yaml")
install(DIRECTORY deploy/systemd/env/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cefc/systemd/env
        COMPONENT runtime)
install(PROGRAMS deploy/slurm/submit-study.sh deploy/slurm/study-array.sbatch deploy/slurm/study-merge.sbatch
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cefc/slurm COMPONENT runtime)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs COMPONENT runtime)
install(FILES deploy/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/deploy COMPONENT runtime)
install(FILES netem/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/netem COMPONENT runtime)

# The units name the programs by absolute path: the install prefix's bin/, decided at
# install time (`cmake --install --prefix P`, or /usr in the Debian package); the source
# units say /usr/local/bin, the default prefix. Into <prefix>/lib/systemd/system.
file(GLOB _cefc_units ${PROJECT_SOURCE_DIR}/deploy/systemd/*.service)
install(CODE "set(CEFC_UNITS \"${_cefc_units}\")\nset(CEFC_BINDIR \"${CMAKE_INSTALL_BINDIR}\")"
        COMPONENT runtime)
install(SCRIPT cmake/install_units.cmake COMPONENT runtime)
# Debian packages: `make package` (cpack -G DEB in the build tree, prefix /usr).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cefc)
set(CPACK_PACKAGE_VENDOR "cefc")
set(CPACK_PACKAGE_CONTACT "cefc maintainers <cefc@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# Staged with DESTDIR, so install-time code (the units) sees the real prefix /usr.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME cefc)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
# The plotting scripts need Debian's matplotlib; without it a run still records and
# says that figures were not made.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "python3-matplotlib, python3-numpy")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libcefc-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "libeigen3-dev (>= 3.4), libspdlog-dev, nlohmann-json3-dev, cyclonedds-dev (>= 0.10), libyaml-cpp-dev, zlib1g-dev, libzstd-dev")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "coupled-error formation control for omni-directional robot chains\n The agents, the plant, the packet router, the DDS config generator and the cefc\n front end (sim, run, collect, reproduce, study, keys). Built from git commit\n ${CEFC_GIT_COMMIT}.")
set(CPACK_COMPONENT_DEV_DESCRIPTION
    "coupled-error formation control: headers, libraries, CMake package\n find_package(cefc CONFIG): cefc::core, cefc::agent (the DDS-free follower) and the\n DDS side (cefc::dds, cefc::agent_dds). Built from git commit ${CEFC_GIT_COMMIT}.")
include(CPack)
