#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Figures and balances of the grate-furnace case (placeholder, filled in the next commit)."""
