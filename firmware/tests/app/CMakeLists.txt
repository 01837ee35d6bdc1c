# SPDX-License-Identifier: Apache-2.0
tfg_add_test(test_bus_app test_bus_app.c LIBS tfg_app tfg_fakes)
tfg_add_test(test_link_srv test_link_srv.c link_srv_fakes.c LIBS tfg_app)
# The grip app alone: its own fakes of the bus app and the flash (no tfg_app).
tfg_add_test(test_grip_app test_grip_app.c ${PROJECT_SOURCE_DIR}/app/grip_app.c)
target_include_directories(test_grip_app PRIVATE ${PROJECT_SOURCE_DIR}/app)

# The link server fuzz target, driven without libFuzzer: seed corpus plus generated inputs.
set(TFG_FUZZ_SRC ${PROJECT_SOURCE_DIR}/fuzz)
add_executable(fuzz_link_srv_replay ${TFG_FUZZ_SRC}/fuzz_link_srv.c
                                    ${TFG_FUZZ_SRC}/standalone_link_srv_main.c
                                    ${TFG_FUZZ_SRC}/fuzz_replay.c link_srv_fakes.c)
target_include_directories(fuzz_link_srv_replay PRIVATE ${TFG_FUZZ_SRC} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fuzz_link_srv_replay PRIVATE tfg_app tfg_core)
file(GLOB TFG_LINK_SRV_CORPUS CONFIGURE_DEPENDS ${TFG_FUZZ_SRC}/corpus/link_srv/*)
add_test(NAME fuzz_link_srv_replay COMMAND fuzz_link_srv_replay ${TFG_LINK_SRV_CORPUS})
# The tactile path into the grasp and the link, against fakes of the tactile and grip apps.
tfg_add_test(test_tactile_bridge test_tactile_bridge.c ${PROJECT_SOURCE_DIR}/app/tactile_bridge.c
             ${PROJECT_SOURCE_DIR}/app/tactile_link.c)
target_include_directories(test_tactile_bridge PRIVATE ${PROJECT_SOURCE_DIR}/app)
tfg_add_test(test_link_tactile test_link_tactile.c link_srv_fakes.c LIBS tfg_app)
# The force network app with the real generated model, fakes of the grip and tactile apps
# (installed through its io table), and the visual_tokens chunk handler.
tfg_add_test(test_force_net_app test_force_net_app.c ${PROJECT_SOURCE_DIR}/app/force_net_app.c
             ${PROJECT_SOURCE_DIR}/app/link_visual.c LIBS tfg_force_net)
target_include_directories(test_force_net_app PRIVATE ${PROJECT_SOURCE_DIR}/app)
