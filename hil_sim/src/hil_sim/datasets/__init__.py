# SPDX-License-Identifier: Apache-2.0
"""Training data made by the simulator: ``force_demos`` (scripted grasps of the five task
objects with an expert force label, for the RETAF force network)."""
