# SPDX-License-Identifier: Apache-2.0
# int8 kernels and the network executor of the on-board force network.
target_sources(tfg_core PRIVATE nn_dot.c nn_fc.c nn_conv.c nn_conv_simd.c nn_softmax.c nn_elementwise.c nn_net.c)
