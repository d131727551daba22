"""hsl: a language and toolchain for hierarchical robot programs learned from demonstrations."""

__version__ = "0.1.0"
