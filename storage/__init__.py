"""Atomic file writes: a crash never leaves a torn checkpoint, report or eval set."""
