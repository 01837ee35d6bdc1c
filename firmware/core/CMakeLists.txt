# SPDX-License-Identifier: Apache-2.0
# tfg_core: portable, hardware-free firmware logic. Each module adds its own
# sources with target_sources() in its folder.
add_library(tfg_core STATIC tfg_version.c)
target_include_directories(tfg_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                           ${CMAKE_CURRENT_SOURCE_DIR}/../hal)
add_subdirectory(dxl)
add_subdirectory(bus)
add_subdirectory(nn)
add_subdirectory(tactile)
add_subdirectory(link)
add_subdirectory(force)
add_subdirectory(grasp)
add_subdirectory(teleop)
add_subdirectory(usb)
add_subdirectory(image)
