# SPDX-License-Identifier: Apache-2.0
# STM32F405 port: bare-metal startup, clock tree, HAL implementations and the
# images. Outputs, per image: <name>.elf, .bin, .hex, .map and a size check.
#   tfg_fw       the firmware
#   tfg_fw_qemu  the same firmware ending itself after a short self-test run
#                (semihosting SYS_EXIT), for the QEMU smoke tests
option(TFG_SEMIHOSTING "Console also on semihosting (guarded: harmless without a debugger)" ON)
option(TFG_QEMU_EXIT "Also build tfg_fw_qemu.elf, the self-ending QEMU test image" ON)
# Host link transport: usb = CDC-ACM device on OTG FS (usb_otgfs_stm32.c, stack in core/usb;
# QEMU's netduinoplus2 has no OTG FS model, where USB stays off: no 48 MHz clock on HSI),
# uart = USART3 PB10/PB11 at 1 Mbit/s with the same framing, none = no link.
set(TFG_LINK usb CACHE STRING "Host link transport: usb, uart or none")
set_property(CACHE TFG_LINK PROPERTY STRINGS usb uart none)
if(NOT TFG_LINK MATCHES "^(usb|uart|none)$")
  message(FATAL_ERROR "TFG_LINK must be usb, uart or none (got '${TFG_LINK}')")
endif()
set(TFG_FLASH_BUDGET_KB 256 CACHE STRING "Flash budget: text + rodata + data image (KB)")
set(TFG_RAM_BUDGET_KB 96 CACHE STRING "SRAM budget: stack reserve + data + bss + noinit (KB)")

find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(port_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(linker_script ${port_dir}/stm32f405.ld)

# Everything but the run policy and the semihosting choice, shared by both images.
# An object library, not a static one: the strong ISR definitions must win
# over the weak aliases in startup.c even though nothing calls them by name.
# (Linking an object library puts all of its objects into the image.)
add_library(tfg_port_stm32 OBJECT
  startup.c fault.c clock.c gpio.c uart_brr.c text.c
  hal_time_stm32.c hal_uart_stm32.c debug_uart.c hal_console_stm32.c hal_nvm_stm32.c
  board.c boot_image.c main.c)
target_sources(tfg_port_stm32 PRIVATE hal_adc_stm32.c hal_gpio_stm32.c)
target_sources(tfg_port_stm32 PRIVATE hal_sys_stm32.c)
if(TFG_LINK STREQUAL "usb")
  target_sources(tfg_port_stm32 PRIVATE usb_otgfs_stm32.c hal_link_usb_stm32.c)
elseif(TFG_LINK STREQUAL "uart")
  target_sources(tfg_port_stm32 PRIVATE hal_link_uart_stm32.c)
else()
  target_sources(tfg_port_stm32 PRIVATE hal_link_none.c)
endif()
target_include_directories(tfg_port_stm32 PUBLIC ${port_dir})
target_link_libraries(tfg_port_stm32 PUBLIC tfg_app tfg_core)

if(TFG_SEMIHOSTING)
  set(semihost_src semihost.c)
else()
  set(semihost_src semihost_off.c)
endif()

function(tfg_stm32_image name)
  cmake_parse_arguments(img "" "" "SOURCES" ${ARGN})
  add_executable(${name} ${img_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${linker_script})
  target_link_libraries(${name} PRIVATE tfg_port_stm32 tfg_app tfg_core)
  target_link_options(${name} PRIVATE
    -T${linker_script}
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map
    -Wl,--cref -Wl,--fatal-warnings)

  set(elf $<TARGET_FILE:${name}>)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${name})
  # The integrity trailer the board checks at boot, written before objcopy copies the ELF.
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/image_stamp.py --elf ${elf}
    VERBATIM)
  add_custom_command(OUTPUT ${out}.bin ${out}.hex ${out}.size.txt
    COMMAND ${CMAKE_OBJCOPY} -O binary ${elf} ${out}.bin
    COMMAND ${CMAKE_OBJCOPY} -O ihex ${elf} ${out}.hex
    COMMAND ${Python3_EXECUTABLE} ${port_dir}/size_report.py
            --size ${CMAKE_SIZE} --elf ${elf}
            --flash-budget-kb ${TFG_FLASH_BUDGET_KB} --ram-budget-kb ${TFG_RAM_BUDGET_KB}
            --stamp ${out}.size.txt
    DEPENDS ${name} ${port_dir}/size_report.py ${PROJECT_SOURCE_DIR}/tools/image_stamp.py
    COMMENT "objcopy + size budget: ${name}"
    VERBATIM)
  add_custom_target(${name}_outputs ALL DEPENDS ${out}.bin ${out}.hex ${out}.size.txt)
endfunction()

tfg_stm32_image(tfg_fw SOURCES run_forever.c ${semihost_src})

# ---- QEMU smoke tests: ctest --test-dir <build> ----
enable_testing()
find_program(TFG_QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT TFG_QEMU_SYSTEM_ARM)
  message(STATUS "qemu-system-arm not found: QEMU smoke tests will be skipped")
  set(TFG_QEMU_SYSTEM_ARM qemu-system-arm)
endif()
set(banner_re "TF-Gripper firmware [0-9.]+ stm32f405 clock=(HSE-PLL|HSI) [0-9]+ Hz")
if(TFG_SEMIHOSTING)
  set(console_channels semihost,usart2)
else()
  set(console_channels usart2)
endif()

add_test(NAME stm32_boots_in_qemu
  COMMAND ${Python3_EXECUTABLE} ${port_dir}/qemu_smoke.py
          --qemu ${TFG_QEMU_SYSTEM_ARM} --elf $<TARGET_FILE:tfg_fw>
          --expect ${banner_re} --expect "image: [0-9]+ bytes, crc32 [0-9A-Fa-fx]+ ok"
          --expect "board: ready" --reject "FAULT" --channels ${console_channels} --timeout 10)
set_tests_properties(stm32_boots_in_qemu PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 30)

# One flipped bit in the code (4 KB into flash): the image check refuses it, the board halts
# before the bus or the link starts, and the previous run's fault record names it.
add_test(NAME stm32_refuses_a_corrupted_image_in_qemu
  COMMAND ${Python3_EXECUTABLE} ${port_dir}/qemu_smoke.py
          --qemu ${TFG_QEMU_SYSTEM_ARM} --elf $<TARGET_FILE:tfg_fw> --corrupt-at 4096
          --expect "image: [0-9]+ bytes, crc32 [0-9A-Fa-fx]+ FAULT: CRC-32 mismatch"
          --reject "board: ready" --channels ${console_channels} --timeout 10)
set_tests_properties(stm32_refuses_a_corrupted_image_in_qemu PROPERTIES
                     SKIP_RETURN_CODE 77 TIMEOUT 30)

if(TFG_SEMIHOSTING)
  # As on a board with no debugger: the semihosting BKPT must be skipped, not crash.
  add_test(NAME stm32_boots_without_semihosting_host
    COMMAND ${Python3_EXECUTABLE} ${port_dir}/qemu_smoke.py
            --qemu ${TFG_QEMU_SYSTEM_ARM} --elf $<TARGET_FILE:tfg_fw> --no-semihosting
            --expect ${banner_re} --expect "board: ready.*semihosting host: no"
            --reject "FAULT" --channels usart2 --timeout 10)
  set_tests_properties(stm32_boots_without_semihosting_host PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 30)
endif()

if(TFG_QEMU_EXIT)
  # Always semihosted: SYS_EXIT is how it leaves QEMU.
  tfg_stm32_image(tfg_fw_qemu SOURCES run_qemu_exit.c semihost.c)
  add_test(NAME stm32_selftest_passes_in_qemu
    COMMAND ${Python3_EXECUTABLE} ${port_dir}/qemu_smoke.py
            --qemu ${TFG_QEMU_SYSTEM_ARM} --elf $<TARGET_FILE:tfg_fw_qemu>
            --expect ${banner_re} --expect "selftest: PASS" --reject "FAULT"
            --channels semihost,usart2 --expect-exit --icount --timeout 10)
  set_tests_properties(stm32_selftest_passes_in_qemu PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 30)
  # The link's start-up never hangs the board: in QEMU (no 48 MHz clock, no OTG FS model)
  # USB stays off and the self-test still runs to its end.
  set(link_re_usb "link: USB off")
  set(link_re_uart "link: UART USART3")
  set(link_re_none "link: none")
  add_test(NAME stm32_link_start_does_not_block_boot_in_qemu
    COMMAND ${Python3_EXECUTABLE} ${port_dir}/qemu_smoke.py
            --qemu ${TFG_QEMU_SYSTEM_ARM} --elf $<TARGET_FILE:tfg_fw_qemu>
            --expect ${link_re_${TFG_LINK}} --expect "selftest: PASS" --reject "FAULT"
            --channels semihost,usart2 --expect-exit --icount --timeout 10)
  set_tests_properties(stm32_link_start_does_not_block_boot_in_qemu PROPERTIES
                       SKIP_RETURN_CODE 77 TIMEOUT 30)
endif()

# int8 kernel benchmark image (firmware/bench/stm32): tfg_nn_bench.elf
add_subdirectory(${PROJECT_SOURCE_DIR}/bench/stm32 ${CMAKE_BINARY_DIR}/bench/stm32)
