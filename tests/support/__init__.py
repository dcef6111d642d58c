"""Test support: programs and helpers shared by several test folders."""
