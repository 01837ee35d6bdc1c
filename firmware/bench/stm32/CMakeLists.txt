# SPDX-License-Identifier: Apache-2.0
# tfg_nn_bench.elf: the int8 kernels timed under QEMU netduinoplus2 (see
# bench_nn_main.c; `tfg bench nn` runs it). Added from the STM32 port's
# CMakeLists, whose variables (port_dir, linker_script) it uses; the same
# startup and clocks as the firmware, none of its application.
set(bench_dir ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(tfg_nn_bench
  ${bench_dir}/bench_nn_main.c ${bench_dir}/bench_count.c
  ${port_dir}/startup.c ${port_dir}/fault.c ${port_dir}/clock.c ${port_dir}/gpio.c
  ${port_dir}/uart_brr.c ${port_dir}/debug_uart.c ${port_dir}/text.c ${port_dir}/semihost.c
  ${port_dir}/hal_sys_stm32.c)
set_target_properties(tfg_nn_bench PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${linker_script})
target_include_directories(tfg_nn_bench PRIVATE ${port_dir} ${bench_dir})
target_link_libraries(tfg_nn_bench PRIVATE tfg_core)
target_link_options(tfg_nn_bench PRIVATE -T${linker_script}
  -Wl,-Map=$<TARGET_FILE_DIR:tfg_nn_bench>/tfg_nn_bench.map -Wl,--fatal-warnings)

# Size line on every build (the benchmark's own budget: its 50 KB weight matrix sits in SRAM).
set(bench_size ${CMAKE_CURRENT_BINARY_DIR}/tfg_nn_bench.size.txt)
add_custom_command(OUTPUT ${bench_size}
  COMMAND ${Python3_EXECUTABLE} ${port_dir}/size_report.py --size ${CMAKE_SIZE}
          --elf $<TARGET_FILE:tfg_nn_bench> --flash-budget-kb 256 --ram-budget-kb 120
          --stamp ${bench_size}
  DEPENDS tfg_nn_bench ${port_dir}/size_report.py
  COMMENT "size: tfg_nn_bench"
  VERBATIM)
add_custom_target(tfg_nn_bench_size ALL DEPENDS ${bench_size})

# Runs in a fraction of a second: both inner loops must give the same bytes on the M4.
add_test(NAME stm32_nn_kernel_paths_agree_in_qemu
  COMMAND ${Python3_EXECUTABLE} ${port_dir}/qemu_smoke.py
          --qemu ${TFG_QEMU_SYSTEM_ARM} --elf $<TARGET_FILE:tfg_nn_bench>
          --expect "bench: PASS" --reject "FAIL|NO|FAULT" --channels semihost
          --expect-exit --icount --timeout 20)
set_tests_properties(stm32_nn_kernel_paths_agree_in_qemu PROPERTIES SKIP_RETURN_CODE 77
                     TIMEOUT 40)

# tfg_force_net_bench.elf: the exported force network (models/force_net), whole
# inferences and per layer, C vs SIMD (bench_force_net_main.c; `tfg bench nn --model`
# runs it and reads the network's flash and arena from its map).
add_executable(tfg_force_net_bench
  ${bench_dir}/bench_force_net_main.c ${bench_dir}/bench_count.c
  ${port_dir}/startup.c ${port_dir}/fault.c ${port_dir}/clock.c ${port_dir}/gpio.c
  ${port_dir}/uart_brr.c ${port_dir}/debug_uart.c ${port_dir}/text.c ${port_dir}/semihost.c
  ${port_dir}/hal_sys_stm32.c)
set_target_properties(tfg_force_net_bench PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${linker_script})
target_include_directories(tfg_force_net_bench PRIVATE ${port_dir} ${bench_dir})
target_link_libraries(tfg_force_net_bench PRIVATE tfg_force_net tfg_core)
target_link_options(tfg_force_net_bench PRIVATE -T${linker_script}
  -Wl,-Map=$<TARGET_FILE_DIR:tfg_force_net_bench>/tfg_force_net_bench.map -Wl,--fatal-warnings)

set(force_net_size ${CMAKE_CURRENT_BINARY_DIR}/tfg_force_net_bench.size.txt)
add_custom_command(OUTPUT ${force_net_size}
  COMMAND ${Python3_EXECUTABLE} ${port_dir}/size_report.py --size ${CMAKE_SIZE}
          --elf $<TARGET_FILE:tfg_force_net_bench> --flash-budget-kb ${TFG_FLASH_BUDGET_KB}
          --ram-budget-kb ${TFG_RAM_BUDGET_KB} --stamp ${force_net_size}
  DEPENDS tfg_force_net_bench ${port_dir}/size_report.py
  COMMENT "size: tfg_force_net_bench"
  VERBATIM)
add_custom_target(tfg_force_net_bench_size ALL DEPENDS ${force_net_size})

# A boot hash check and 3 x 2 whole inferences plus one per-layer pass per path: well
# under a second of QEMU. PASS = hash verified and both paths gave the same bytes.
add_test(NAME stm32_force_net_paths_agree_in_qemu
  COMMAND ${Python3_EXECUTABLE} ${port_dir}/qemu_smoke.py
          --qemu ${TFG_QEMU_SYSTEM_ARM} --elf $<TARGET_FILE:tfg_force_net_bench>
          --expect "verify=ok" --expect "bench: PASS" --reject "FAIL|NO|FAULT"
          --channels semihost --expect-exit --icount --timeout 20)
set_tests_properties(stm32_force_net_paths_agree_in_qemu PROPERTIES SKIP_RETURN_CODE 77
                     TIMEOUT 40)
