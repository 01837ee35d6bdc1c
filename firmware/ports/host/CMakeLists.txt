# SPDX-License-Identifier: Apache-2.0
# Host port: the same core and app, with HAL implementations driven by a
# simulator. libtfg_fw is the lockstep library hil_sim loads with ctypes.
add_library(tfg_fw SHARED lockstep.c sim_clock.c hal_host_uart.c hal_host_console.c)
target_sources(tfg_fw PRIVATE hal_host_gpio.c hal_host_adc.c tfg_fw_tactile.c)
target_sources(tfg_fw PRIVATE hal_host_nvm.c tfg_fw_grip.c)
target_link_libraries(tfg_fw PRIVATE tfg_app tfg_core)
target_include_directories(tfg_fw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# libtfg_nn: the int8 kernels of core/nn behind a flat C ABI (tfg_nn.h), for
# the C-vs-Python cross-check of `tfg nn check` (host/src/tfg/nn/c_kernels.py).
add_library(tfg_nn SHARED nn_abi.c)
target_link_libraries(tfg_nn PRIVATE tfg_core)

# Host link (hal_link.h) and its lockstep ABI (tfg_fw_link.h, tfg.link.transport).
target_sources(tfg_fw PRIVATE hal_host_link.c tfg_fw_link.c hal_host_sys.c)
