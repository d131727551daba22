"""Reproducing the papers' experiments in simulation (issue 6): record, learn, evaluate, report."""
