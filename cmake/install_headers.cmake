# Run by `cmake --install` (cmake/install.cmake sets the CEFC_* variables): installs the
# headers of the exported libraries' folders into <prefix>/<includedir>/cefc/<lib>/,
# with the project's own include lines spelled as installed: `#include "core/x.hpp"`
# in the source tree (whose root is on the include path) becomes
# `#include "cefc/core/x.hpp"`, so a consumer puts only <prefix>/<includedir> on its
# path and a fleet's own core/ or agent/ headers cannot clash with cefc's. Honours
# DESTDIR (CPack stages packages that way).
set(_dest "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${CEFC_INCLUDEDIR}/cefc")
foreach(d ${CEFC_HEADER_DIRS})
  file(GLOB_RECURSE headers RELATIVE ${CEFC_SOURCE_DIR}/${d} ${CEFC_SOURCE_DIR}/${d}/*.hpp)
  foreach(h ${headers})
    file(READ ${CEFC_SOURCE_DIR}/${d}/${h} text)
    string(REGEX REPLACE "(#include \")(${CEFC_FOLDERS_REGEX})/" "\\1cefc/\\2/" text "${text}")
    get_filename_component(sub ${d}/${h} DIRECTORY)
    file(MAKE_DIRECTORY ${_dest}/${sub})
    file(WRITE ${_dest}/${d}/${h} "${text}")
    list(APPEND CMAKE_INSTALL_MANIFEST_FILES ${_dest}/${d}/${h})
  endforeach()
  message(STATUS "Installing: ${_dest}/${d}/*.hpp")
endforeach()
