"""Unit conversions used across the package (one home for each)."""

from __future__ import annotations

import math

RPM = 2.0 * math.pi / 60.0  # rad/s per revolution per minute
