find_package(GTest REQUIRED)
include(GoogleTest)

# cefc_add_test(NAME name SOURCES ... LIBS ... [LABELS ...])
function(cefc_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} cefc_options GTest::gtest_main)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 300
                       DISCOVERY_TIMEOUT 60)
endfunction()

# Every test folder with a CMakeLists is added (tests/unit/<lib>, tests/sim, ...).
file(GLOB _cefc_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*
     ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
list(SORT _cefc_test_dirs)
foreach(d ${_cefc_test_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
