# Run by `cmake --install` (cmake/install.cmake sets CEFC_UNITS and CEFC_BINDIR): copies
# the systemd units to <prefix>/lib/systemd/system with /usr/local/bin/ replaced by
# <prefix>/<bindir>/, honouring DESTDIR (CPack stages packages that way).
foreach(u ${CEFC_UNITS})
  get_filename_component(name ${u} NAME)
  file(READ ${u} text)
  string(REPLACE "/usr/local/bin/" "${CMAKE_INSTALL_PREFIX}/${CEFC_BINDIR}/" text "${text}")
  set(dest "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
  file(MAKE_DIRECTORY ${dest})
  file(WRITE ${dest}/${name} "${text}")
  message(STATUS "Installing: ${dest}/${name}")
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES ${dest}/${name})
endforeach()
