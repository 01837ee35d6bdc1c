# SPDX-License-Identifier: Apache-2.0
"""USB identity of the gripper's CDC-ACM device: the same numbers as USB_DESC_VID/PID in
firmware/core/usb/usb_desc.h (a test reads that header and compares).

PLACEHOLDER: 0x1209 is pid.codes' open-source vendor ID and 0x0001 its test PID. A released
gripper needs its own PID from pid.codes; change it here and in usb_desc.h together.
"""

USB_VID = 0x1209
"""pid.codes vendor ID."""
USB_PID = 0x0001
"""pid.codes test product ID (placeholder until one is allocated)."""
