"""Robots bundled with hsl: one folder each (manifest, scene, adapter, teachers)."""
