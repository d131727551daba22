"""The sketches bundled with hsl, installed as package data of ``hsl.programs``."""
