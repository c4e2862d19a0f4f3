"""Differentiable geometric constraints, one file each, registered by their YAML names.

Planned in issue 6; nothing is registered yet.
"""
