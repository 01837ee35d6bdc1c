# SPDX-License-Identifier: Apache-2.0
# CMocka unit tests, mirroring the source tree. Run with ctest.
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)
find_library(CMOCKA_LIBRARY cmocka REQUIRED)

# tfg_add_test(NAME src1.c [src2.c ...] [LIBS lib...]): one executable, one ctest entry.
function(tfg_add_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} tfg_core ${CMOCKA_LIBRARY})
  add_test(NAME ${name} COMMAND ${name})
endfunction()

add_subdirectory(fakes)
add_subdirectory(core/dxl)
add_subdirectory(core/bus)
add_subdirectory(core/nn)
add_subdirectory(core/tactile)
add_subdirectory(core/force)
add_subdirectory(core/grasp)
add_subdirectory(core/teleop)
add_subdirectory(core/link)
add_subdirectory(app)
add_subdirectory(core/usb)
add_subdirectory(core/image)
