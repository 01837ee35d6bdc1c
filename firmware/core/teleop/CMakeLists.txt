# SPDX-License-Identifier: Apache-2.0
# Teleoperation: the leader device's emulated spring and operator-force estimate.
target_sources(tfg_core PRIVATE teleop_leader.c)
