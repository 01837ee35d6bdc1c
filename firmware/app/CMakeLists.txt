# SPDX-License-Identifier: Apache-2.0
# tfg_app: the applications that tie core modules together (still hardware-free:
# they reach the world only through hal/ headers, implemented by each port).
add_library(tfg_app STATIC fw_main.c bus_app.c)
target_include_directories(tfg_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tfg_app PUBLIC tfg_core)
target_sources(tfg_app PRIVATE bus_app_cycle.c bus_app_bg.c grip_app.c)
target_sources(tfg_app PRIVATE tactile_app.c tactile_bridge.c tactile_link.c link_tactile.c)
target_sources(tfg_app PRIVATE link_srv.c link_srv_cmd.c link_app.c)
# The network named in the handshake (model_hash, FORCE_NET capability): ON links the
# generated models/force_net tables into the image (run by force_net_app below).
option(TFG_FORCE_NET "Link the generated force network and report its hash over the link" ON)
if(TFG_FORCE_NET)
  target_sources(tfg_app PRIVATE link_model_force_net.c)
  target_link_libraries(tfg_app PUBLIC tfg_force_net)
else()
  target_sources(tfg_app PRIVATE link_model_none.c)
endif()
# RETAF: the force network app and its visual_tokens command; without the network
# (TFG_FORCE_NET OFF) a stub that never runs and refuses tokens.
if(TFG_FORCE_NET)
  target_sources(tfg_app PRIVATE force_net_app.c)
else()
  target_sources(tfg_app PRIVATE force_net_app_none.c)
endif()
target_sources(tfg_app PRIVATE link_visual.c)
