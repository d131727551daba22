"""Reproducing the papers' experiments in simulation: record, learn, evaluate, report."""
